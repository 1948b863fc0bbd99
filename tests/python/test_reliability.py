"""Reliability and security III (issue 28) in the module: Ctrl-C ends a long call within a second
with KeyboardInterrupt, bad arguments are isd.InputError, the CLI's limits, no cache directory."""
import os
import signal
import subprocess
import sys
import time

import pytest

import isd


def test_a_list_as_a_parameter_value_is_an_input_error():
    with pytest.raises(isd.InputError) as e:
        isd.load("passive", set={"c": [1, 2]})
    assert "set['c'] must be a number" in str(e.value)


def test_road_and_simulation_keywords_must_be_numbers(passive):
    with pytest.raises(isd.InputError):
        passive.rms(speed=[20])
    with pytest.raises(isd.InputError):
        passive.rms(method="simulation", duration="long")


def test_loads_has_the_16_mib_limit_of_files():
    text = "network big\n" + "#" * (16 * 1024 * 1024) + "\n"
    with pytest.raises(isd.InputError) as e:
        isd.loads(text)
    assert "16 MiB" in str(e.value)


def test_freq_has_the_cli_cap_on_frequencies(passive):
    # range() has a length without holding its items: the cap is checked before any conversion.
    with pytest.raises(isd.InputError) as e:
        passive.freq(range(1, 10**7 + 1))
    assert "at most 100000" in str(e.value)
    assert len(passive.freq([1.0, 2.0])["BA"]) == 2  # the cap leaves ordinary calls alone


LONG_CALLS = {
    "rms": "net.rms(method='simulation', duration=9e4, dt=1e-3)",
    "simulate": "net.simulate(9e4, dt=1e-3, decimate=1000000)",
    "optimize": "net.optimize(algorithm='paper-ga', method='simulation', duration=9e4, population=60,"
                " generations=1000)",
}


@pytest.mark.parametrize("call", sorted(LONG_CALLS))
def test_ctrl_c_ends_a_long_call_within_a_second(call):
    code = (
        "import sys, time, isd\n"
        "net = isd.load('passive')\n"
        "print('ready', flush=True)\n"
        "t0 = time.monotonic()\n"
        "try:\n"
        f"    {LONG_CALLS[call]}\n"
        "    print('finished', flush=True)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted %.3f' % time.monotonic(), flush=True)\n"
        # The handler of Python is back: a second Ctrl-C in plain Python code interrupts as usual.
        "    try:\n"
        "        time.sleep(30)\n"
        "    except KeyboardInterrupt:\n"
        "        print('again', flush=True)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=os.environ.copy())
    try:
        assert p.stdout.readline().strip() == "ready"
        time.sleep(1.0)  # well inside the call
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        line = p.stdout.readline().split()
        assert line and line[0] == "interrupted", (line, p.stderr.read())
        assert float(line[1]) - sent < 1.0, f"KeyboardInterrupt came {float(line[1]) - sent:.2f} s after SIGINT"
        time.sleep(0.3)
        p.send_signal(signal.SIGINT)
        assert p.stdout.readline().strip() == "again"
        assert p.wait(timeout=10) == 0
    finally:
        p.kill()
        p.wait()


@pytest.mark.parametrize("home", [None, "/dev/null/home"])
def test_no_cache_directory_still_runs_shipped_and_user_networks(tmp_path, home):
    env = {k: v for k, v in os.environ.items() if k not in ("ISD_CACHE_DIR", "XDG_CACHE_HOME", "HOME")}
    if home:
        env["HOME"] = home
    text = open(os.path.join(os.environ["ISD_SOURCE_DIR"], "networks", "passive.isd")).read()
    text = text.replace("network passive", "network passive_nocache")
    code = (
        "import isd\n"
        # A simulation needs the user network's compiled model (linear answers would interpret it).
        "print(isd.load('passive').rms(method='simulation', duration=5)['rms']['BA'])\n"
        f"print(isd.loads({text!r}).rms(method='simulation', duration=5)['rms']['BA'])\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False,
                       cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    shipped, user = (float(x) for x in p.stdout.split())
    assert shipped == pytest.approx(user, rel=1e-9)
    assert "privately without caching" in p.stderr
