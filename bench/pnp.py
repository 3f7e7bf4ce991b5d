"""Benchmark `pnp`: solvePnPGlobal against cv2.solvePnP (SQPNP + solvePnPRefineLM).

Run with ``scripts/bench pnp`` (or ``PYTHONPATH=build/python python3 bench/pnp.py [--quick]``); writes
``build/bench/pnp.json`` ($GLOBALOPT_BENCH_DIR/pnp.json):
``{"cases": [{"set": "standard"|"hard", "points", "noise_px", "trials", "certified_fraction",
"median_s", "max_s", "opencv_median_s", "worse_than_opencv": int, "better_than_opencv": int}]}``.

Instances. K = [[800, 0, 320], [0, 800, 240], [0, 0, 1]], no distortion, a random rotation (angle
uniform in [0, π)), the object centred in front of the camera. "standard": points uniform in
[-1, 1]³ at 4–8 units, 1 px noise, 6–100 points. "hard" (DESIGN §6): near-planar objects (z noise
0.02 around a plane) 8–15 units away, 8 px noise, 5–6 points — where SQPnP + LM can stop in a local
minimum. Trial j of a case is seeded by "bench-pnp-{set}-{points}-{j}".

Timing: wall time per call (time.perf_counter; the Python overhead is microseconds against
milliseconds); OpenCV's is SQPNP + RefineLM together. Checks: the pixel cost recomputed with
cv2.projectPoints for both poses; worse/better mean above/below OpenCV's by more than 1e-6
relative; the report's cost must match the recomputed one and its lower bound must not exceed
OpenCV's cost (a feasible pose) — a violation is printed and makes the exit code 1.
"""

import argparse
import json
import os
import pathlib
import statistics
import sys
import time
import zlib

import cv2
import numpy as np

import globalopt

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "test"))
from oracles import projection as O  # noqa: E402  the pose scenes, shared with test/test_pnp.py

K = O.POSE_K
REL = 1e-6
instance = O.pose_scene


def cost(X, u, r, t):
    p, _ = cv2.projectPoints(X, r, t, K, None)
    return float(((p.reshape(-1, 2) - u) ** 2).sum())


def run_case(set_name, n, trials):
    ours_t, cv_t, certified, worse, better, bad = [], [], 0, 0, 0, 0
    noise = None
    for j in range(trials):
        rng = np.random.default_rng(zlib.crc32(("bench-pnp-%s-%d-%d" % (set_name, n, j)).encode()))
        X, u, noise = instance(rng, n, set_name == "hard")
        t0 = time.perf_counter()
        ok, r, t, rep = globalopt.solvePnPGlobal(X, u, K, None, return_report=True)
        ours_t.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        c_cv = np.inf
        try:
            ok2, r2, t2 = cv2.solvePnP(X, u, K, None, flags=cv2.SOLVEPNP_SQPNP)
            if ok2:
                r2, t2 = cv2.solvePnPRefineLM(X, u, K, None, r2, t2)
                R2, _ = cv2.Rodrigues(r2)
                if np.all((R2 @ X.T + t2.reshape(3, 1))[2] > 0):  # a pose behind the camera is no pose
                    c_cv = cost(X, u, r2, t2)
        except cv2.error:
            pass
        cv_t.append(time.perf_counter() - t0)
        c = cost(X, u, r, t) if ok else np.inf
        certified += rep.status == globalopt.STATUS_OPTIMAL
        worse += c > c_cv * (1 + REL) + 1e-12
        better += c < c_cv * (1 - REL)
        if ok and abs(c - rep.cost) > 1e-6 * (1 + c) or rep.lowerBound > c_cv * (1 + 1e-9) + 1e-12:
            bad += 1
            print("  check failed: %s %d trial %d: cost %.9g report %.9g lb %.9g opencv %.9g"
                  % (set_name, n, j, c, rep.cost, rep.lowerBound, c_cv))
    return dict(set=set_name, points=n, noise_px=noise, trials=trials, certified_fraction=certified / trials,
                median_s=statistics.median(ours_t), max_s=max(ours_t), opencv_median_s=statistics.median(cv_t),
                worse_than_opencv=int(worse), better_than_opencv=int(better)), bad


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="few trials, for iteration")
    args = ap.parse_args()
    cases = [("standard", n, 4 if args.quick else 10) for n in (6, 10, 20, 30, 50, 100)]
    cases += [("hard", n, 6 if args.quick else 20) for n in (5, 6)]
    rows, bad = [], 0
    print("solvePnPGlobal vs cv2.solvePnP(SQPNP) + solvePnPRefineLM (relTol 1 %, one thread)")
    print("%-9s %6s %6s %7s %10s %10s %10s %6s %7s" % ("set", "points", "trials", "cert", "median s", "max s",
                                                       "cv med s", "worse", "better"))
    for set_name, n, trials in cases:
        row, b = run_case(set_name, n, trials)
        bad += b
        rows.append(row)
        print("%-9s %6d %6d %7.3f %10.4f %10.4f %10.5f %6d %7d" % (
            set_name, n, trials, row["certified_fraction"], row["median_s"], row["max_s"], row["opencv_median_s"],
            row["worse_than_opencv"], row["better_than_opencv"]), flush=True)
    out = pathlib.Path(os.environ.get("GLOBALOPT_BENCH_DIR", "build/bench")) / "pnp.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"cases": rows}, indent=1))
    print("wrote", out)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
