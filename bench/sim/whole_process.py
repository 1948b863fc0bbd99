#!/usr/bin/env python3
"""Whole-process time of `isd rms series_isd --method simulation --duration 9995` (10^7 RK4 steps
with the 5 s transient) against the hand-written program handwritten_series_isd.cpp (the same
model, road and scheme; std::mt19937_64 + std::normal_distribution; -O3 -march=native).

  bench/sim/whole_process.py --isd build/cli/isd --handwritten build/bench/sim/handwritten_series_isd
  bench/sim/whole_process.py ... --check      # short runs, RMS compared, nothing timed (a CTest)

The programs run in turn, `--repeats` times each; it prints the median wall and CPU (user + sys of
the process and its threads) seconds of each and their ratios. Wall time is the measure (isd draws
a long run's noise on a second thread); on a loaded machine it is noisy, so compare within one run. The target (issue #21) is isd ≤ 0.67×
the hand-written program. Both print their RMS values, so the comparison also shows they agree.
"""
import argparse
import os
import statistics
import subprocess
import sys
import time


def run(cmd):
    """(wall s, cpu s, stdout) of one run."""
    r0 = os.times()
    t0 = time.perf_counter()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, check=True)
    wall = time.perf_counter() - t0
    r1 = os.times()
    return wall, (r1.children_user - r0.children_user) + (r1.children_system - r0.children_system), p.stdout


def isd_rms(out):
    """BA, SWS, DTL from `isd rms` text output."""
    vals = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0] in ("BA", "SWS", "DTL"):
            vals[parts[0]] = float(parts[1])
    return [vals["BA"], vals["SWS"], vals["DTL"]]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--isd", required=True, action="append",
                    help="the isd program; repeat it to time several builds in the same run (before/after)")
    ap.add_argument("--handwritten", required=True)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--check", action="store_true", help="10^6 steps once each, RMS against the covariance")
    a = ap.parse_args()

    duration, steps = (995, 1_000_000) if a.check else (9995, 10_000_000)
    isd_args = ["rms", "series_isd", "--method", "simulation", "--duration", str(duration)]
    hw_cmd = [a.handwritten, str(steps)]
    if a.check:
        isd_cmd = [a.isd[0]] + isd_args
        exact = isd_rms(run([a.isd[0], "rms", "series_isd", "--method", "covariance"])[2])
        sim = isd_rms(run(isd_cmd)[2])
        hw = [float(v) for v in run(hw_cmd)[2].split()]
        print("exact      ", exact)
        print("isd        ", sim)
        print("handwritten", hw)
        # 995 s of simulation: each RMS within a few per cent of the exact one (its 95 % CI is ~1 %).
        bad = [(n, e, s, h) for n, e, s, h in zip(("BA", "SWS", "DTL"), exact, sim, hw)
               if abs(s / e - 1) > 0.05 or abs(h / e - 1) > 0.05]
        if bad:
            print("RMS disagree:", bad, file=sys.stderr)
            return 1
        return 0

    progs = [(f"isd[{k}]" if len(a.isd) > 1 else "isd", [p] + isd_args) for k, p in enumerate(a.isd)]
    progs.append(("handwritten", hw_cmd))
    times = {n: [] for n, _ in progs}
    outs = {}
    for i in range(a.repeats):
        order = progs[i % len(progs):] + progs[:i % len(progs)]  # rotate, so no program always runs first
        for name, cmd in order:
            wall, cpu, out = run(cmd)
            times[name].append((wall, cpu))
            outs[name] = out
    med = {n: (statistics.median(w for w, _ in t), statistics.median(c for _, c in t)) for n, t in times.items()}
    hw = med["handwritten"]
    print(f"{'':12} {'wall s (median)':>16} {'cpu s (median)':>15} {'wall ratio':>11} {'cpu ratio':>10}"
          f"   runs: {a.repeats} each, in turn; ratio = isd / hand-written, target <= 0.67")
    for n, _ in progs:
        print(f"{n:12} {med[n][0]:16.3f} {med[n][1]:15.3f} {med[n][0] / hw[0]:11.3f} {med[n][1] / hw[1]:10.3f}")
    for k, p in enumerate(a.isd):
        print(f"{progs[k][0]:12} = {p}")
    for n, _ in progs[:-1]:
        print(f"RMS {n:12}:", isd_rms(outs[n]))
    print(f"RMS {'handwritten':12}:", [float(v) for v in outs["handwritten"].split()])
    return 0


if __name__ == "__main__":
    sys.exit(main())
