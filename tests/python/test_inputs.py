"""Signal inputs from Python (docs/inputs.md): isd.load(..., inputs=[...]) as --input."""
import math
import os

import pytest

import isd

EXAMPLES = os.path.join(os.environ.get("ISD_SOURCE_DIR", "."), "examples", "inputs")


def test_bump_replaces_the_road_of_a_shipped_car():
    net = isd.load("passive", inputs=["bump road disp bump height = 0.05 duration = 0.1 at = 0.2"])
    s = net.simulate(1.0)
    assert set(["t", "bump", "BA", "peak", "vdv", "mean_square"]) <= set(s.keys())
    assert s["bump"].max() == pytest.approx(0.05, rel=1e-3)
    # At rest before the bump: the road was replaced, so there is no road noise.
    before = s["t"] < 0.2
    assert abs(s["BA"][before]).max() == 0.0
    assert s["peak"]["BA"] > 0


def test_random_walk_is_nan_with_a_reason():
    r = isd.load(os.path.join(EXAMPLES, "tmd_base_acceleration.isd")).rms()
    assert math.isnan(r["rms"]["disp_floor"])
    assert "random walk" in r["refused"]["disp_floor"]
    assert r["rms"]["drift"] > 0


def test_bad_input_raises_with_its_place():
    with pytest.raises(isd.InputError, match=r"--input:1:12: error: unknown input kind 'whte'"):
        isd.load("passive", inputs=["q road acc whte intensity = 1"])


BUMP_CAR = """network bump_car
param ms = 320
param mu = 45
param kt = 190000
param ks = 21770  [5000, 30000]
param cs = 1023   [200, 3000]
mass body zs ms
mass wheel zu mu
spring suspension zs zu k = ks
damper shock zs zu c = cs
spring tyre zu road k = kt
input bump road disp bump height = 0.1 duration = 0.2 at = 0.1
output BA = acc(zs)
output SWS = disp(zs) - disp(zu)
"""


def test_time_domain_objective_agrees_with_simulate():
    net = isd.loads(BUMP_CAR)
    r = net.optimize(objective=["peak(BA)"], constraint=["peak(SWS) <= 0.09"], population=8, generations=2,
                     seed=3, duration=1.5, no_refine=True)
    assert r["gradient"] == "none"
    td = r["time_domain"]
    assert td["duration_s"] == 1.5 and td["inputs"] == "deterministic"
    best = isd.loads(BUMP_CAR, set={k: v for k, v in r["best"].items()})
    s = best.simulate(td["duration_s"], dt=td["dt_s"])
    assert s["peak"]["BA"] == pytest.approx(r["objectives"]["peak(BA)"], rel=1e-12)
    assert s["peak"]["SWS"] == pytest.approx(r["constraints"][0]["value"], rel=1e-12)


def test_road_simulation_reports_the_time_domain_figures():
    s = isd.load("passive").simulate(2.0, transient=0.5)
    for key in ("peak", "vdv", "mean_square"):
        assert s[key]["BA"] > 0
    assert s["peak"]["BA"] == pytest.approx(abs(s["BA"]).max(), rel=1e-15)
    assert s["mean_square"]["BA"] == pytest.approx((s["BA"] ** 2).mean(), rel=1e-12)
