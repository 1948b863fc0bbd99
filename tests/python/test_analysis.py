"""isd.load, rms, freq, simulate, linear: the contract's Python API, checked against `isd … --json`."""
import numpy as np
import pytest

import isd
from conftest import cli_json, run_cli


def test_load_shipped_network_by_name(passive):
    assert passive.name == "passive"
    assert passive.outputs == ["BA", "SWS", "DTL"]
    assert passive.params["k1"] == 21770.0
    assert passive.inputs[:3] == ["q", "qd", "qdd"]


def test_set_overrides_a_parameter():
    net = isd.load("passive", set={"k1": 25000.5, "c": "1500"})
    assert net.params["k1"] == 25000.5
    assert net.params["c"] == 1500.0


def test_rms_covariance_equals_cli_bit_for_bit():
    net = isd.load("passive", set={"k1": 0.1 + 25000.2})
    r = net.rms(road="D", speed=25.0)
    j = cli_json("rms", "passive", "--set", "k1=" + repr(0.1 + 25000.2), "--road", "D", "--speed", "25")
    assert r["method"] == "covariance"
    assert r["rms"] == j["rms"]  # exact: the same code on the same doubles
    assert r["road"] == j["road"]


def test_rms_simulation_with_ci_equals_cli():
    net = isd.load("passive")
    r = net.rms(method="simulation", duration=20, seed=7, f0=0.5)
    j = cli_json("rms", "passive", "--method", "simulation", "--duration", "20", "--seed", "7", "--f0", "0.5")
    assert r["rms"] == j["rms"] and r["ci95"] == j["ci95"]
    assert r["simulation"]["seed"] == 7
    other = net.rms(method="simulation", duration=20, seed=8, f0=0.5)
    assert other["rms"] != r["rms"]  # the seed matters


def test_rms_equivalent_linearization_equals_cli():
    net = isd.load("passive", set={"eps": 1, "k3": 5e7})
    r = net.rms(method="equivalent-linearization", kappa=2e-6)
    j = cli_json("rms", "passive", "--set", "eps=1", "--set", "k3=5e7", "--method", "equivalent-linearization",
                 "--kappa", "2e-6")
    assert r["rms"] == j["rms"] and r["iterations"] == j["iterations"] > 0
    assert r["road"]["kappa_m3_per_cycle"] == j["road"]["kappa_m3_per_cycle"]


def test_rms_road_options_change_the_result(passive):
    base = passive.rms()["rms"]["BA"]
    assert passive.rms(intensity_scale=4.0)["rms"]["BA"] == pytest.approx(2 * base, rel=1e-12)
    assert passive.rms(g0=1e-6, road="A")["rms"]["BA"] != base


def test_freq_linear_is_complex_and_matches_cli(passive):
    j = cli_json("freq", "passive", "--from", "0.1", "--to", "30", "--points", "40")
    f = np.array(j["frequency_hz"])
    h = passive.freq(f)
    assert set(h) == {"BA", "SWS", "DTL"}
    for out in h:
        assert h[out].dtype == np.complex128 and h[out].shape == f.shape
        np.testing.assert_allclose(np.abs(h[out]), j["magnitude"][out], rtol=1e-15, atol=0)
        np.testing.assert_allclose(np.degrees(np.angle(h[out])), j["phase_deg"][out], rtol=1e-13, atol=1e-12)


def test_freq_nonlinear_method_gives_magnitudes():
    net = isd.load("passive", set={"eps": 1, "k3": 5e7})
    j = cli_json("freq", "passive", "--set", "eps=1", "--set", "k3=5e7", "--from", "1", "--to", "5", "--points", "3",
                 "--method", "harmonic-balance", "--amplitude", "0.02")
    h = net.freq(j["frequency_hz"], method="harmonic-balance", amplitude=0.02)
    assert h["BA"].dtype == np.float64
    for out in h:
        assert list(h[out]) == j["magnitude"][out]
    assert list(net.freq(j["frequency_hz"], method="harmonic-balance")["BA"]) != j["magnitude"]["BA"]  # amplitude


def test_simulate_arrays_match_cli_csv(passive):
    h = passive.simulate(2.0, dt=0.002, seed=5, road="B")
    _, out, _ = run_cli("simulate", "passive", "--duration", "2", "--dt", "0.002", "--seed", "5", "--road", "B",
                        "--csv", "-")
    rows = np.loadtxt(out.splitlines()[1:], delimiter=",")
    assert list(h)[:5] == ["t", "q", "BA", "SWS", "DTL"]
    for measure in ("peak", "vdv", "mean_square"):  # over the run, as `isd simulate --json` reports them
        assert set(h[measure]) == {"BA", "SWS", "DTL"}
    assert h["peak"]["BA"] == pytest.approx(np.max(np.abs(h["BA"])), rel=1e-12)
    assert len(h["t"]) == rows.shape[0]
    for k, name in enumerate(["t", "q", "BA", "SWS", "DTL"]):
        np.testing.assert_allclose(h[name], rows[:, k], rtol=1e-11, atol=1e-14)  # the CSV has 12 digits
    again = passive.simulate(2.0, dt=0.002, seed=5, road="B")
    assert np.array_equal(again["BA"], h["BA"])  # seeded: the same road realisation
    assert not np.array_equal(passive.simulate(2.0, dt=0.002, seed=6, road="B")["BA"], h["BA"])


def test_linear_equals_derive_numeric(passive):
    A, B, C, D = passive.linear()
    j = cli_json("derive", "passive", "--numeric")
    for M, key in ((A, "A"), (B, "B"), (C, "C"), (D, "D")):
        assert np.array_equal(M, np.array(j[key], dtype=float)), key
    assert A.shape == (len(passive.states), len(passive.states))
    assert B.shape == (len(passive.states), len(passive.inputs))
    # The linear model reproduces freq(): H = C (jωI − A)⁻¹ (B0 + jω B1 − ω² B2) + D0 + jω D1 − ω² D2.
    w = 2 * np.pi * 1.5
    u = np.zeros(B.shape[1], complex)
    u[:3] = [1, 1j * w, -w * w]
    y = C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B @ u) + D @ u
    np.testing.assert_allclose(y, [passive.freq([1.5])[o][0] for o in passive.outputs], rtol=1e-10)


def test_loads_from_text_equals_the_file(tmp_path):
    text = open(isd_network_path("passive")).read()
    text = "\n".join(l for l in text.splitlines() if not l.startswith(("baseline", "objective", "constraint")))
    net = isd.loads(text, set={"c": 1200})
    assert net.rms()["rms"] == isd.load("passive", set={"c": 1200}).rms()["rms"]


def test_fill_a_slot_equals_cli():
    net = isd.load("qc_slot", fill={"strut": "series_strut"})
    assert any(p.startswith("strut.") for p in net.params)
    j = cli_json("rms", "qc_slot", "--fill", "strut=series_strut")
    assert net.rms()["rms"] == j["rms"]


def test_gil_is_released_during_a_long_computation(passive):
    import threading
    import time

    def run(duration):
        return passive.rms(method="simulation", duration=duration, seed=2)

    duration = 50.0  # long enough that holding the GIL would show as one long gap
    while True:
        t0 = time.monotonic()
        run(duration)
        if time.monotonic() - t0 > 0.3:
            break
        duration *= 4
    stamps = []
    worker = threading.Thread(target=run, args=(duration,))
    start = time.monotonic()
    worker.start()
    while worker.is_alive():
        stamps.append(time.monotonic())
        time.sleep(0.002)
    # Holding the GIL would leave the main thread one or two turns of its loop; released, it runs
    # many (counted, not timed, so a loaded machine cannot fail the test).
    assert len(stamps) >= 20, len(stamps)


def isd_network_path(name):
    import os
    return os.path.join(os.environ["ISD_SOURCE_DIR"], "networks", name + ".isd")


def test_integrator_keywords_reach_the_simulation_as_on_the_cli():
    # Issue #21: a stiff tyre at dt = 0.01 s is beyond RK4's limit, so auto runs CVODE, as `isd rms` does.
    net = isd.load("series_isd", set={"k2": 5e6})
    r = net.rms(method="simulation", duration=10, dt=0.01, seed=3)
    j = cli_json("rms", "series_isd", "--set", "k2=5e6", "--method", "simulation", "--duration", "10",
                 "--dt", "0.01", "--seed", "3")
    assert r["simulation"]["integrator"] == "cvode" == j["simulation"]["integrator"]
    assert r["rms"] == j["rms"]
    with pytest.raises(Exception, match="step"):
        net.rms(method="simulation", duration=10, dt=0.01, integrator="rk4")
    s = isd.load("series_isd").simulate(1.0, integrator="cvode", rtol=1e-8)
    assert len(s["t"]) == 1000
    with pytest.raises(Exception, match="integrator"):
        net.simulate(1.0, integrator="euler")


USER_NETWORK = """network py_user_car
param m1 = 300
param m2 = 40
param k1 = 20000
param c = 1500
param b = 150
param kt = 180000
mass body sprung m1
mass wheel unsprung m2
spring main sprung unsprung k = k1
inerter inerter sprung mid b = b
damper damper mid unsprung c = c
spring tyre unsprung road k = kt
road road
output BA = acc(sprung)
output SWS = disp(sprung) - disp(unsprung)
output DTL = force(tyre)
"""


def test_linear_answers_of_a_user_network_need_no_compiler(tmp_path, monkeypatch):
    # docs/codegen.md: rms() (covariance), freq() (linear), linear() and hinf() are interpreted; the
    # first simulation compiles, and so fails with a compiler that cannot run.
    monkeypatch.setenv("ISD_CXX", "/bin/false")
    monkeypatch.setenv("ISD_CACHE_DIR", str(tmp_path / "empty-cache"))
    net = isd.loads(USER_NETWORK)
    r = net.rms()
    assert r["method"] == "covariance" and all(v > 0 for v in r["rms"].values())
    h = net.freq([0.5, 1.0, 10.0])
    assert len(h["BA"]) == 3
    A, B, C, D = net.linear()
    assert A.shape == (5, 5)
    assert net.hinf()["hinf"]["DTL"] > 0
    assert not (tmp_path / "empty-cache").exists() or not any((tmp_path / "empty-cache").iterdir())
    with pytest.raises(Exception, match="/bin/false"):
        net.rms(method="simulation", duration=5)
