"""Weighted outputs from Python (docs/weightings.md): `weight = W` works through isd.load(...)."""
import cmath
import math
import os

import numpy as np
import pytest

import isd

CAR = os.path.join(os.environ.get("ISD_SOURCE_DIR", "."), "examples", "comfort", "quarter_car_comfort.isd")


def wk(f):
    """|Wk(j2πf)| of ISO 2631-1 (f1 0.4, f2 100, f3 = f4 12.5 Hz, Q4 0.63, f5 2.37, f6 3.35 Hz, Q 0.91)."""
    s = 2j * math.pi * f
    w = lambda x: 2 * math.pi * x  # noqa: E731
    q = 1 / math.sqrt(2)
    hh = s * s / (s * s + w(0.4) * s / q + w(0.4) ** 2)
    hl = w(100) ** 2 / (s * s + w(100) * s / q + w(100) ** 2)
    ht = (1 + s / w(12.5)) / (1 + s / (0.63 * w(12.5)) + s * s / w(12.5) ** 2)
    hs = (s * s + w(2.37) * s / 0.91 + w(2.37) ** 2) / (s * s + w(3.35) * s / 0.91 + w(3.35) ** 2)
    return hh * hl * ht * hs


def test_weighted_output_is_an_output():
    net = isd.load(CAR)
    r = net.rms()
    ratio = r["rms"]["BAw"] / r["rms"]["BA"]
    assert 0.7 < ratio < 0.85  # the weighting moves BA by about a fifth
    f = np.array([0.5, 1.3, 6.3, 20.0])
    h = net.freq(f)
    for i, fi in enumerate(f):
        want = wk(fi) * h["BA"][i]
        assert abs(h["BAw"][i] - want) <= 1e-9 * abs(want)
    assert abs(wk(1.0)) == pytest.approx(0.482, abs=5e-4)
    assert abs(wk(6.3)) == pytest.approx(1.054, abs=5e-4)
    assert cmath.isfinite(h["BAw"][0])


def test_unknown_weighting_raises_with_its_place(tmp_path):
    bad = tmp_path / "bad.isd"
    bad.write_text(open(CAR).read().replace("weight = Wk", "weight = Wq"))
    with pytest.raises(isd.InputError, match=r"bad.isd:\d+:\d+: error: unknown weighting 'Wq'.*did you mean 'Wk'"):
        isd.load(str(bad))
