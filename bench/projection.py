"""Benchmark `projection`: certified resection and homographies vs a local baseline and SCIP.

Run with ``scripts/bench projection`` (or ``PYTHONPATH=build/python python3 bench/projection.py``);
writes ``build/bench/projection.json`` ($GLOBALOPT_BENCH_DIR/projection.json) and prints a table.
``--quick``: a few trials per row, L2_L2 only on the real data, SCIP on 3 + 1 instances (for iterating).

What is solved (everything with globalopt's default Params — relTol 1 %, polish on — and
numThreads = 1):

* ``resection`` — the paper's Table 2: the §6.1 setup (test/oracles/projection.py
  ``resection_scene``: a camera 2 units from the origin looking at it, f ≈ 500 px, principal point
  (320, 240), points uniform in [−1, 1]³, σ = 1 px), 6, 10, 20, 50, 70 and 100 points, each norm.
  Trial j of size n is seeded by "bench-projection-resection-{n}-{j}" and is the same scene for every
  norm. 200 trials for L2_L2; fewer for the L1 norms (their Python baseline costs ~0.1–0.5 s a trial;
  the row's "note" says so).
* ``real`` — the paper's Tables 4–5: every dinosaur camera (36; 3D points the derived L2 triangulation
  of all 4983 tracks) and every corridor camera (11; VGG's bt.p3d), resected from the points it sees.
* ``homography`` — the CMP planar pairs (data/README.md §4; model B → A, so src = B, dst = A): the 8
  ground-truth matches and the tentative matches within 3 px of the ground-truth H (ExtremeZoom has
  only 3 of those: no row), L2_L2.
* ``scip`` — 6 and 20 points of the resection setup, L2_L2, by SCIP (PySCIPOpt) as a nonconvex QCQP:
  Hartley-normalised data, translated so that point 1 is the origin; unknowns the 11 entries of the
  camera with P₃₄ = 1 (so point 1's depth is 1); depths g_i = p₃·X̃_i ≥ 1e-6 as variables bounded by
  interval arithmetic over the box; residual variables r_ik with r_ik·g_i = (p_k − y_ik p₃)·X̃_i;
  objective t ≥ Σ r², residuals in pixels (r = normalised residual / s, so that SCIP's absolute
  feasibility tolerance is negligible against them). Bounds from the local incumbent p_loc (cost UB):
  p ∈ p_loc ± ½‖p_loc‖∞ per entry, |r| ≤ 1.5·√UB + 1 px, t ≤ 1.5·UB + 1 px²; the incumbent is handed
  to SCIP as a start solution. SCIP's point is recosted exactly here. Gap limit 1 % (``limits/gap``),
  one thread, ``--scip-time-limit`` (120 s) per instance; SCIP's own clock (``getSolvingTime()``, no model building). SCIP searches only its box (an
  easier problem than ours); a time-limited SCIP run counts with its limit as its time (so
  ratio_to_scip is then a lower bound).

How it is timed. Ours: time.perf_counter around each Python call (binding included); the library's
own ``report.timeTotal`` is kept as ``lib_median_s``. Local baseline (``local_median_s``): the
normalised DLT + Levenberg–Marquardt on the squared error (scipy least_squares, MINPACK, analytic
Jacobian), and for L2_L1 / L1_L1 IRLS + Powell on the true cost from the LM point
(``oracles.projection.local_baseline``), timed with perf_counter around the whole chain — Python +
scipy, so its overhead inflates it. For homographies the local baseline is cv2.findHomography(src,
dst, 0) (C++ DLT + LM), the median of 5 calls, and ours the median of 5 calls.

Checks (the table prints them; exit 1 if any answer is wrong). Every returned matrix is recosted here
(``oracles.projection.cost``, which requires every depth > 0) and must match report.cost to 1e-6;
report.lowerBound ≤ report.cost. ``worse_than_local``: trials whose certified cost exceeds the local
cost by more than 1e-6·(1 + local) (only where the local answer is feasible); ``lb_violations``: a
certified lower bound above a feasible local / SCIP / dataset cost (a broken certificate);
``worse_than_scip``: our cost above SCIP's best point's true cost·(1 + 1e-6) + 1e-9; for real cameras
``worse_than_dataset``: above the dataset camera's own reprojection cost (a feasible point).
"""

import argparse
import json
import os
import pathlib
import statistics
import sys
import time
import warnings
import zlib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "test"))
import cv2  # noqa: E402
import globalopt  # noqa: E402  the build tree's package: scripts/bench builds first
from oracles import projection as O  # noqa: E402

NORMS = [("L2_L2", globalopt.NORM_L2_L2), ("L2_L1", globalopt.NORM_L2_L1), ("L1_L1", globalopt.NORM_L1_L1)]
SIZES = (6, 10, 20, 50, 70, 100)
WORSE_REL = 1e-6
PAPER = {  # Kahl et al. IJCV 2008, mean seconds (Table 2 resection L2_L2; Tables 4–5 per camera)
    ("resection", 6): 42.8, ("resection", 20): 72.7, ("resection", 100): 246.0,
    ("real", "dinosaur"): 273.0, ("real", "corridor"): 1434.0,
}


def hash_seed(s):
    return zlib.crc32(s.encode())


def median(xs):
    xs = [x for x in xs if x is not None and np.isfinite(x)]
    return float(statistics.median(xs)) if xs else float("nan")


def mean(xs):
    xs = [x for x in xs if x is not None and np.isfinite(x)]
    return float(np.mean(xs)) if xs else float("nan")


class Checks:
    def __init__(self):
        self.failures = []

    def answer(self, where, M, rep, src, dst, norm, strict=True):
        """Recost a usable answer; returns the true cost (inf if none). strict: every depth > 0 with M's
        own sign (estimateProjectionGlobal); else one common sign (findHomographyGlobal's H₃₃ = 1)."""
        if rep.lowerBound > rep.cost * (1 + 1e-9) + 1e-12:
            self.failures.append(f"{where}: LB {rep.lowerBound} > cost {rep.cost}")
        if M is None:
            if rep.status == globalopt.STATUS_OPTIMAL:
                self.failures.append(f"{where}: OPTIMAL without a matrix")
            return np.inf
        c = O.cost(M, src, dst, norm)
        if not (O.in_front(M, src) if strict else O.feasible(M, src)):
            self.failures.append(f"{where}: returned matrix puts a point behind")
        elif not abs(c - rep.cost) <= 1e-6 * max(1.0, abs(c)):
            self.failures.append(f"{where}: reported cost {rep.cost} vs true cost {c}")
        return c

    def lower_bound(self, where, rep, feasible_cost):
        if np.isfinite(feasible_cost) and rep.lowerBound > feasible_cost * (1 + 1e-6) + 1e-9:
            self.failures.append(f"{where}: certified LB {rep.lowerBound} above a feasible cost {feasible_cost}")
            return 1
        return 0


def ours(src, dst, norm_code):
    p = globalopt.Params(norm=norm_code, numThreads=1)
    t0 = time.perf_counter()
    M, rep = globalopt.estimateProjectionGlobal(src, dst, p)
    return M, rep, time.perf_counter() - t0


def local(src, dst, norm):
    t0 = time.perf_counter()
    H, c = O.local_baseline(src, dst, norm)
    return H, c, time.perf_counter() - t0


# ----- resection (Table 2) ---------------------------------------------------------------------

def run_resection(n, norm, code, trials, checks):
    rows = []
    for j in range(trials):
        rng = np.random.default_rng(hash_seed(f"bench-projection-resection-{n}-{j}"))
        X, x, _ = O.resection_scene(rng, n)
        M, rep, t = ours(X, x, code)
        c = checks.answer(f"resection n={n} {norm} trial {j}", M, rep, X, x, norm)
        _, cl, tl = local(X, x, norm)
        lbv = checks.lower_bound(f"resection n={n} {norm} trial {j}", rep, cl)
        rows.append(dict(t=t, lib=rep.timeTotal, status=rep.status, cost=c, local=cl, tl=tl, lbv=lbv,
                         socp=rep.socpSolves, it=rep.iterations))
    st = np.array([r["status"] for r in rows])
    worse = [r for r in rows if np.isfinite(r["local"]) and r["cost"] > r["local"] + WORSE_REL * (1 + r["local"])]
    better = [r for r in rows if np.isfinite(r["local"]) and r["cost"] < r["local"] - WORSE_REL * (1 + r["local"])]
    out = {"points": n, "norm": norm, "trials": trials,
           "mean_s": mean([r["t"] for r in rows]), "median_s": median([r["t"] for r in rows]),
           "iteration_limit_pct": 100.0 * float(np.mean(st == globalopt.STATUS_ITERATION_LIMIT)),
           "certified_fraction": float(np.mean(st == globalopt.STATUS_OPTIMAL)),
           "local_median_s": median([r["tl"] for r in rows]),
           "worse_than_local": len(worse),
           "lib_median_s": median([r["lib"] for r in rows]),
           "max_s": float(max(r["t"] for r in rows)),
           "mean_socp_solves": mean([r["socp"] for r in rows]),
           "max_iterations": int(max(r["it"] for r in rows)),
           "better_than_local": len(better),
           "lb_violations": int(sum(r["lbv"] for r in rows))}
    return out


# ----- real cameras (Tables 4–5) ---------------------------------------------------------------

def run_real(name, norm, code, checks):
    ds = O.load_dataset(name)
    rows = []
    for k, (X, x, P) in enumerate(O.camera_problems(ds)):
        M, rep, t = ours(X, x, code)
        c = checks.answer(f"{name} camera {k} {norm}", M, rep, X, x, norm)
        cP = O.cost(P, X, x, norm)
        _, cl, tl = local(X, x, norm)
        lbv = checks.lower_bound(f"{name} camera {k} {norm}", rep, min(cP, cl))
        rows.append(dict(t=t, lib=rep.timeTotal, status=rep.status, cost=c, local=cl, tl=tl, data=cP, lbv=lbv,
                         n=len(X), socp=rep.socpSolves, it=rep.iterations, brief=rep.brief()))
    st = np.array([r["status"] for r in rows])
    out = {"name": name, "norm": norm, "cameras": len(rows),
           "points_min": int(min(r["n"] for r in rows)), "points_max": int(max(r["n"] for r in rows)),
           "certified_fraction": float(np.mean(st == globalopt.STATUS_OPTIMAL)),
           "iteration_limit_pct": 100.0 * float(np.mean(st == globalopt.STATUS_ITERATION_LIMIT)),
           "mean_s": mean([r["t"] for r in rows]), "median_s": median([r["t"] for r in rows]),
           "max_s": float(max(r["t"] for r in rows)), "lib_mean_s": mean([r["lib"] for r in rows]),
           "mean_socp_solves": mean([r["socp"] for r in rows]),
           "max_iterations": int(max(r["it"] for r in rows)),
           "local_median_s": median([r["tl"] for r in rows]),
           "worse_than_local": int(sum(1 for r in rows if np.isfinite(r["local"]) and
                                       r["cost"] > r["local"] + WORSE_REL * (1 + r["local"]))),
           "worse_than_dataset": int(sum(1 for r in rows if r["cost"] > r["data"] * (1 + 1e-9) + 1e-12)),
           "lb_violations": int(sum(r["lbv"] for r in rows)),
           "per_camera_s": [round(r["t"], 5) for r in rows]}
    return out, rows


# ----- homographies ----------------------------------------------------------------------------

def run_homographies(checks, repeat=5):
    out = []
    p = globalopt.Params(numThreads=1)
    for scene in O.CMP_SCENES:
        for kind, (src, dst) in O.cmp_sets(scene).items():
            if len(src) < 4:
                continue
            times, times_cv = [], []
            for _ in range(repeat):
                t0 = time.perf_counter()
                H, mask, rep = globalopt.findHomographyGlobal(src, dst, 0, params=p, return_report=True)
                times.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                Hc, _ = cv2.findHomography(src, dst, 0)
                times_cv.append(time.perf_counter() - t0)
            c = checks.answer(f"{scene} {kind}", H, rep, src, dst, "L2_L2", strict=False)
            cc = O.cost(Hc, src, dst)
            lbv = checks.lower_bound(f"{scene} {kind}", rep, cc)
            out.append({"scene": scene, "set": kind, "points": int(len(src)),
                        "certified": bool(rep.status == globalopt.STATUS_OPTIMAL),
                        "median_s": median(times), "local_median_s": median(times_cv),
                        "cost": float(c), "local_cost": float(cc),
                        "worse_than_local": int(bool(np.isfinite(cc) and c > cc * (1 + 1e-9) + 1e-12)),
                        "socp_solves": int(rep.socpSolves), "lb_violations": lbv})
    return out


# ----- SCIP ------------------------------------------------------------------------------------

def scip_resection(X, x, H0, time_limit):
    """L2_L2 resection by SCIP as a nonconvex QCQP (see the module docstring)."""
    import pyscipopt

    Ts, Td = O.hartley(X), O.hartley(x)
    Xn, yn = O._apply(Ts, X), O._apply(Td, x)
    s = Td[0, 0]  # a normalised residual is s × the pixel residual
    S = np.eye(4)
    S[:3, 3] = -Xn[0]
    Xt = O.homog(Xn - Xn[0])
    P0 = Td @ H0 @ np.linalg.inv(S @ Ts)
    P0 = P0 / P0[2, 3]  # point 1's depth: > 0 for a feasible incumbent
    r0 = ((Xt @ P0[:2].T) / (Xt @ P0[2])[:, None] - yn) / s  # pixels
    ub = float(np.sum(r0 ** 2))
    m = pyscipopt.Model()
    m.hideOutput()
    m.setParam("limits/gap", 0.01)
    m.setParam("limits/time", time_limit)
    m.setParam("lp/threads", 1)
    m.setParam("parallel/maxnthreads", 1)
    h = 0.5 * float(np.max(np.abs(P0)))
    keys = [(i, j) for i in range(3) for j in range(4) if (i, j) != (2, 3)]
    p = {k: m.addVar(f"p{k[0]}{k[1]}", lb=P0[k] - h, ub=P0[k] + h) for k in keys}

    def row(i, Xi):
        return pyscipopt.quicksum(p[i, j] * Xi[j] for j in range(4) if (i, j) != (2, 3)) + \
            (float(Xi[3]) if i == 2 else 0.0)

    rb = 1.5 * np.sqrt(ub) + 1.0
    t = m.addVar("t", lb=0.0, ub=1.5 * ub + 1.0)
    rs, gs = [], []
    for k, Xi in enumerate(Xt):
        spread = h * float(np.sum(np.abs(Xi[:3])))
        glo = max(1e-6, float(P0[2] @ Xi) - spread)
        ghi = max(glo, float(P0[2] @ Xi) + spread)
        gv = m.addVar(f"g{k}", lb=glo, ub=ghi)
        m.addCons(gv == row(2, Xi))
        gs.append(gv)
        for c in range(2):
            r = m.addVar(f"r{k}_{c}", lb=-rb, ub=rb)
            m.addCons(r * gv == (row(c, Xi) - float(yn[k, c]) * row(2, Xi)) * (1.0 / s))
            rs.append((r, float(r0[k, c])))
    m.addCons(pyscipopt.quicksum(r * r for r, _ in rs) <= t)
    m.setObjective(t, "minimize")
    sol = m.createSol()  # the local incumbent as a start
    for k in keys:
        m.setSolVal(sol, p[k], float(P0[k]))
    for k, gv in enumerate(gs):
        m.setSolVal(sol, gv, float(P0[2] @ Xt[k]))
    for r, v in rs:
        m.setSolVal(sol, r, v)
    m.setSolVal(sol, t, ub)
    m.addSol(sol, free=True)  # checked by SCIP at presolve; kept if feasible
    m.optimize()
    res = dict(time=m.getSolvingTime(), status=m.getStatus(), dual=m.getDualbound(), cost=np.inf)
    if m.getNSols() > 0:
        best = m.getBestSol()
        P = np.array([[m.getSolVal(best, p[i, j]) if (i, j) != (2, 3) else 1.0 for j in range(4)] for i in range(3)])
        res["cost"] = O.cost(np.linalg.solve(Td, P) @ S @ Ts, X, x)
    return res


def run_scip(n, trials, time_limit, checks):
    rows = []
    for j in range(trials):
        rng = np.random.default_rng(hash_seed(f"bench-projection-resection-{n}-{j}"))
        X, x, _ = O.resection_scene(rng, n)
        M, rep, t = ours(X, x, globalopt.NORM_L2_L2)
        c = checks.answer(f"scip n={n} trial {j}", M, rep, X, x, "L2_L2")
        Hl, cl, _ = local(X, x, "L2_L2")
        s = scip_resection(X, x, Hl, time_limit)
        checks.lower_bound(f"scip n={n} trial {j}", rep, s["cost"])
        rows.append(dict(t=t, cost=c, scip=s))
        print(f"    SCIP n={n} trial {j}: {s['time']:.2f} s ({s['status']}), ours {1e3 * t:.1f} ms", file=sys.stderr,
              flush=True)
    sm, om = median([r["scip"]["time"] for r in rows]), median([r["t"] for r in rows])
    return {"points": n, "median_s": sm, "ours_median_s": om, "ratio_to_scip": sm / om,
            "worse_than_scip": int(sum(1 for r in rows if r["cost"] > r["scip"]["cost"] * (1 + WORSE_REL) + 1e-9)),
            "trials": trials, "scip_time_limit_s": time_limit,
            "scip_timeouts": int(sum(1 for r in rows if r["scip"]["status"] == "timelimit")),
            "scip_statuses": sorted({r["scip"]["status"] for r in rows}),
            "better_than_scip": int(sum(1 for r in rows if r["cost"] < r["scip"]["cost"] * (1 - WORSE_REL) - 1e-9)),
            "scip_dual_above_ours": int(sum(1 for r in rows if r["scip"]["dual"] > r["cost"] * (1 + 1e-6) + 1e-9))}


# ----- main ------------------------------------------------------------------------------------

def ms(x):
    return f"{1e3 * x:9.2f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="few trials, L2_L2 on the real data, SCIP 3 + 1")
    ap.add_argument("--trials", type=int, default=None, help="resection trials for L2_L2 (200; --quick 10)")
    ap.add_argument("--robust-trials", type=int, default=None, help="for L2_L1 / L1_L1 (50; --quick 5)")
    ap.add_argument("--scip-trials", default=None, help="'n6,n20' SCIP instances (10,5; --quick 3,1)")
    ap.add_argument("--scip-time-limit", type=float, default=120.0)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    warnings.simplefilter("ignore", RuntimeWarning)
    t_start = time.time()
    checks = Checks()
    n_l2 = args.trials or (10 if args.quick else 200)
    n_rob = args.robust_trials or (5 if args.quick else 50)
    scip_n = [int(v) for v in (args.scip_trials or ("3,1" if args.quick else "10,5")).split(",")]

    # warm up (page-in, first-call work) before timing anything
    X, x, _ = O.resection_scene(np.random.default_rng(0), 20)
    for _, code in NORMS:
        ours(X, x, code)

    resection = []
    for name, code in NORMS:
        for n in SIZES:
            trials = n_l2 if name == "L2_L2" else n_rob
            row = run_resection(n, name, code, trials, checks)
            if trials < 200:
                row["note"] = (f"{trials} trials, not 200: " + (
                    "--quick" if args.quick else
                    "the Python L1 baseline (IRLS + Powell) costs 0.1–0.5 s a trial, and ours up to ~0.5 s"))
            resection.append(row)
            print(f"  resection {name} n={n}: {trials} trials, median {1e3 * row['median_s']:.2f} ms "
                  f"({time.time() - t_start:.0f} s)", file=sys.stderr, flush=True)

    real, real_rows = [], {}
    for ds in ("dinosaur", "corridor"):
        for name, code in (NORMS[:1] if args.quick else NORMS):
            row, rows = run_real(ds, name, code, checks)
            real.append(row)
            real_rows[(ds, name)] = rows
            print(f"  real {ds} {name}: mean {row['mean_s']:.3f} s ({time.time() - t_start:.0f} s)", file=sys.stderr,
                  flush=True)

    homography = run_homographies(checks)
    print(f"  homographies ({time.time() - t_start:.0f} s)", file=sys.stderr, flush=True)

    scip = [run_scip(n, k, args.scip_time_limit, checks) for n, k in zip((6, 20), scip_n)]
    print(f"  SCIP ({time.time() - t_start:.0f} s)", file=sys.stderr, flush=True)

    # ----- table -----
    print("\nResection (paper Table 2: §6.1 setup, σ = 1 px), certified at relTol 1 %, numThreads 1; "
          "times per trial, ms (wall, Python call)")
    hdr = (f"{'norm':5s} {'pts':>4s} {'n':>4s} {'cert':>5s} {'itlim%':>6s} {'median':>9s} {'mean':>9s} "
           f"{'max':>9s} {'socp':>5s} {'split':>5s} {'local':>9s} {'worse':>5s} {'better':>6s} {'lbv':>3s} "
           f"{'paper mean':>10s}")
    print(hdr)
    print("-" * len(hdr))
    for r in resection:
        pap = PAPER.get(("resection", r["points"])) if r["norm"] == "L2_L2" else None
        print(f"{r['norm']:5s} {r['points']:4d} {r['trials']:4d} {r['certified_fraction']:5.3f} "
              f"{r['iteration_limit_pct']:6.1f} {ms(r['median_s'])} {ms(r['mean_s'])} {ms(r['max_s'])} "
              f"{r['mean_socp_solves']:5.1f} {r['max_iterations']:5d} {ms(r['local_median_s'])} "
              f"{r['worse_than_local']:5d} {r['better_than_local']:6d} {r['lb_violations']:3d} "
              + (f"{pap:9.1f}s" if pap else ""))
    print("\nReal resection (paper Tables 4–5), every camera from the points it sees; times per camera, ms")
    hdr = (f"{'dataset':9s} {'norm':5s} {'cams':>4s} {'points':>9s} {'cert':>5s} {'median':>9s} {'mean':>9s} "
           f"{'max':>9s} {'socp':>5s} {'split':>5s} {'local':>9s} {'worse':>5s} {'>data':>5s} {'lbv':>3s} "
           f"{'paper mean':>10s}")
    print(hdr)
    print("-" * len(hdr))
    for r in real:
        pap = PAPER.get(("real", r["name"])) if r["norm"] == "L2_L2" else None
        print(f"{r['name']:9s} {r['norm']:5s} {r['cameras']:4d} {r['points_min']:4d}–{r['points_max']:<4d} "
              f"{r['certified_fraction']:5.3f} {ms(r['median_s'])} {ms(r['mean_s'])} {ms(r['max_s'])} "
              f"{r['mean_socp_solves']:5.1f} {r['max_iterations']:5d} {ms(r['local_median_s'])} "
              f"{r['worse_than_local']:5d} {r['worse_than_dataset']:5d} {r['lb_violations']:3d} "
              + (f"{pap:9.0f}s" if pap else ""))
    for (ds, name), rows in real_rows.items():
        if name == "L2_L2":
            print(f"  {ds} L2_L2 per camera (ms): " + " ".join(f"{1e3 * r['t']:.0f}" for r in rows))
    print("\nHomographies, CMP pairs (L2_L2, px²); local = cv2.findHomography(src, dst, 0); median of 5 calls, ms")
    hdr = (f"{'scene':14s} {'set':9s} {'pts':>4s} {'cert':>5s} {'ours':>9s} {'cv2':>9s} {'cost':>12s} "
           f"{'cv2 cost':>12s} {'socp':>4s} {'worse':>5s}")
    print(hdr)
    print("-" * len(hdr))
    for r in homography:
        print(f"{r['scene']:14s} {r['set']:9s} {r['points']:4d} {str(r['certified']):>5s} {ms(r['median_s'])} "
              f"{ms(r['local_median_s'])} {r['cost']:12.6g} {r['local_cost']:12.6g} {r['socp_solves']:4d} "
              f"{r['worse_than_local']:5d}")
    print("\nSCIP (nonconvex QCQP, gap 1 %, one thread, box around the local incumbent), L2_L2 resection")
    for r in scip:
        print(f"  {r['points']:3d} points, {r['trials']} trials: SCIP median {r['median_s']:.3f} s "
              f"(timeouts {r['scip_timeouts']} at {r['scip_time_limit_s']:.0f} s; {r['scip_statuses']}), ours "
              f"{1e3 * r['ours_median_s']:.2f} ms, ratio_to_scip {r['ratio_to_scip']:.0f}; ours worse "
              f"{r['worse_than_scip']}, better {r['better_than_scip']}, SCIP dual bound above our cost "
              f"{r['scip_dual_above_ours']}")
    if checks.failures:
        print(f"\nCHECKS FAILED ({len(checks.failures)}):")
        for f in checks.failures[:30]:
            print("  " + f)
    else:
        print("\nchecks: every answer recosted and consistent; no certified lower bound above a feasible cost")
    print(f"\ntotal {time.time() - t_start:.0f} s (load average {os.getloadavg()[0]:.1f}, {os.cpu_count()} CPUs)")

    out = pathlib.Path(args.out) if args.out else \
        pathlib.Path(os.environ.get("GLOBALOPT_BENCH_DIR", ROOT / "build/bench")) / "projection.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"resection": resection, "real": real, "homography": homography, "scip": scip},
                              indent=2) + "\n")
    print(f"wrote {out}")
    return 1 if checks.failures else 0


if __name__ == "__main__":
    sys.exit(main())
