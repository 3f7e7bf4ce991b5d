"""Benchmark `triangulation`: certified N-view triangulation on real data vs local and SCIP baselines.

Run with ``scripts/bench triangulation`` (or ``PYTHONPATH=build/python python3 bench/triangulation.py``);
writes ``build/bench/triangulation.json`` ($GLOBALOPT_BENCH_DIR/triangulation.json) and prints a table.
``--quick``: dinosaur324 and corridor, L2_L2 only, SCIP on 30 points (for iterating).

What is solved. Every track of three real sets (``globalopt.datasets``, data/README.md): the
Oxford dinosaur (36 views, all 4983 tracks), its 324-track subset (≥ 7 views each) and the
corridor (11 views, 737 points), each under the three norms L2_L2 (px²), L2_L1 and L1_L1 (px),
by ``globalopt.triangulatePoints`` with the default Params (relTol 1 %, polish on) and
numThreads = 1. Per-point times are the library's own clock, ``report.itemTime``.

Baseline "local" (DLT + local polish, what a practitioner would run): per point, a normalised
N-view DLT (each view's points and camera conditioned by the Hartley similarity of all that view's
observations, each row of A scaled to unit norm), then Levenberg–Marquardt on the squared
reprojection error (scipy.optimize.least_squares, method "lm", analytic Jacobian, tolerances
1e-10) — the L2_L2 answer; for L2_L1 and L1_L1, Nelder–Mead on the true cost from the L2 point,
in coordinates whitened by the L2 Jacobian (a unit step ≈ 1 px of reprojection; xatol 1e-7,
fatol 1e-10; restarted from its end, up to twice, while that lowers the cost by > 1e-9
relative — plain NM stalls on the kinks of L1_L1 in about a third of the points). Timed per
point with time.perf_counter around the whole per-point chain (DLT + LM [+ NM]). That is Python +
scipy, so its per-call overhead inflates the time: ratio_to_local is conservative for us.
``--local-sample N`` runs it on a seeded sample of N points per dataset only (the JSON then says
so in "local_sample").

Fields per dataset × norm: certified_fraction = share of points with itemStatus == OPTIMAL;
median_s / mean_s / p99_s of itemTime; mean_iterations / mean_socp_solves of itemIterations /
itemSocpSolves; local_median_s; ratio_to_local = local_median_s / median_s (> 1: we are faster);
worse_than_local = points whose certified cost exceeds the local cost by more than
1e-6·(1 + local cost), counted only where the local point is in front of all its cameras;
mean_cost / local_mean_cost = mean per-point cost in the norm's units, over the points both have a
finite cost for.

SCIP. A fixed seeded sample of 200 dinosaur tracks (30 with --quick), L2_L2, posed for PySCIPOpt
as a nonconvex QCQP: unknowns X = (x, y, z, 1), depths g_k = p3_k·X ≥ 1e-6 (each camera first
scaled so g_k = 1 at the local point), residuals r with r_k,1·g_k = (p1_k − u_k p3_k)·X and
r_k,2·g_k = (p2_k − v_k p3_k)·X, objective t ≥ Σ r² (epigraph). Bounds from the local incumbent
(cost UB): X in the box X_local ± ρ/2 per coordinate, ρ the distance from X_local to its nearest
camera centre; |r| ≤ 1.5·√UB + 1 px, t ≤ 1.5·UB + 1. Gap limit 1 % (``limits/gap``), one thread,
60 s per point. SCIP's own clock (model.getSolvingTime(), no model building) against our
itemTime on the same points in one batch: ratio_to_scip = SCIP median / ours median;
worse_than_scip = points whose certified cost exceeds the true reprojection cost of SCIP's best
point·(1 + 1e-6) + 1e-9. SCIP searches only its box (an easier problem than ours), so a
win for SCIP there is possible without either being wrong; the converse (our certified lower
bound above a cost SCIP attains) would be a broken certificate and is counted as lb_violations.

threads2_speedup = wall time of the whole dinosaur L2_L2 batch with numThreads = 1 over the same
with numThreads = 2 (best of three runs each, same process; with --quick: dinosaur324). The
machine's load average is printed next to it: other work on the machine distorts it most.

Checks (reported, not asserted, except crashes): no point's certified cost may be NaN (exit 1
if any); every usable point's returned 3D point is recosted here and must match itemCost; our
certified itemLowerBound must not exceed the local cost or SCIP's (lb_violations). Those counts
are printed with the table.
"""

import argparse
import json
import os
import pathlib
import statistics
import sys
import time
import warnings

import numpy as np
from scipy.optimize import OptimizeWarning, least_squares, minimize

ROOT = pathlib.Path(__file__).resolve().parents[1]
import globalopt  # noqa: E402  the build tree's package: scripts/bench builds first
from globalopt import datasets as D  # noqa: E402

NORMS = [("L2_L2", globalopt.NORM_L2_L2), ("L2_L1", globalopt.NORM_L2_L1), ("L1_L1", globalopt.NORM_L1_L1)]
SCIP_SEED = 20080101  # Kahl et al., IJCV 2008
SCIP_TIME_LIMIT = 60.0
WORSE_REL = 1e-6
USABLE = None  # filled in main(): statuses whose point and cost may be used


def median(xs):
    xs = [x for x in xs if x is not None and np.isfinite(x)]
    return float(statistics.median(xs)) if xs else float("nan")


# ----- the per-point geometry -----------------------------------------------------------------

def hartley(x):
    """3×3 similarity taking the finite columns of x (2×M) to centroid 0, mean distance √2."""
    v = x[:, np.isfinite(x[0])]
    if v.shape[1] == 0:
        return np.eye(3)
    c = v.mean(axis=1)
    s = np.sqrt(2) / max(np.mean(np.linalg.norm(v - c[:, None], axis=0)), 1e-12)
    return np.array([[s, 0, -s * c[0]], [0, s, -s * c[1]], [0, 0, 1.0]])


class Tracks:
    """Per-point views of a Dataset: cameras (k×3×4), observations (k×2), conditioned copies."""

    def __init__(self, ds):
        self.ds = ds
        vis = ds.visibility()
        T = [hartley(x) for x in ds.points2d]
        Pn = [t @ P for t, P in zip(T, ds.Ps)]
        xn = [t[:2, :2] @ x + t[:2, 2:] for t, x in zip(T, ds.points2d)]
        self.views = [np.flatnonzero(vis[:, j]) for j in range(ds.n_points)]
        self.P = [np.stack([ds.Ps[k] for k in v]) for v in self.views]
        self.x = [np.stack([ds.points2d[k][:, j] for k in v]) for j, v in enumerate(self.views)]
        self.Pn = [np.stack([Pn[k] for k in v]) for v in self.views]
        self.xn = [np.stack([xn[k][:, j] for k in v]) for j, v in enumerate(self.views)]

    def __len__(self):
        return len(self.views)


def project(P, X):
    """(k, 2) projections and (k,) depths of the Euclidean point X under cameras P (k×3×4)."""
    y = P[:, :, :3] @ X + P[:, :, 3]
    return y[:, :2] / y[:, 2:], y[:, 2]


def point_cost(norm, P, x, X):
    r = project(P, X)[0] - x
    if norm == "L2_L2":
        return float(np.sum(r * r))
    if norm == "L2_L1":
        return float(np.sum(np.hypot(r[:, 0], r[:, 1])))
    return float(np.sum(np.abs(r)))


def dlt(Pn, xn):
    """Normalised N-view DLT (conditioned data, unit rows); the Euclidean point, or None at infinity."""
    A = np.concatenate([xn[:, :1] * Pn[:, 2] - Pn[:, 0], xn[:, 1:] * Pn[:, 2] - Pn[:, 1]])
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    Xh = np.linalg.svd(A)[2][-1]
    return Xh[:3] / Xh[3] if abs(Xh[3]) > 1e-12 * np.linalg.norm(Xh) else None


def _lm_fun(X, P, x):
    return (project(P, X)[0] - x).ravel()


def _lm_jac(X, P, x):
    y = P[:, :, :3] @ X + P[:, :, 3]
    w = y[:, 2:]
    J = (P[:, :2, :3] - (y[:, :2] / w)[:, :, None] * P[:, 2:, :3]) / w[:, :, None]
    return J.reshape(-1, 3)


def local_point(P, Pn, x, xn):
    """DLT + LM (L2_L2) for one point; returns (X, seconds)."""
    t0 = time.perf_counter()
    X0 = dlt(Pn, xn)
    if X0 is None or not np.all(np.isfinite(X0)):
        return None, time.perf_counter() - t0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", OptimizeWarning)
        r = least_squares(_lm_fun, X0, jac=_lm_jac, args=(P, x), method="lm", x_scale="jac",
                          ftol=1e-10, xtol=1e-10, gtol=1e-10)
    return r.x, time.perf_counter() - t0


def robust_point(norm, P, x, X2):
    """Nelder–Mead on the L2_L1 / L1_L1 cost from the L2 point X2; returns (X, seconds)."""
    t0 = time.perf_counter()
    U, S, Vt = np.linalg.svd(_lm_jac(X2, P, x), full_matrices=False)
    W = Vt.T / np.maximum(S, 1e-12 * S[0])  # X = X2 + W y: a unit y moves the residuals by ≈ 1 px
    step = max(0.1, float(np.sqrt(np.mean((project(P, X2)[0] - x) ** 2))))
    simplex = np.vstack([np.zeros(3), step * np.eye(3)])
    f = (lambda y: point_cost(norm, P, x, X2 + W @ y))
    y, fy = np.zeros(3), np.inf
    for _ in range(3):  # NM stalls on the kinks of L1_L1: restart from its end while that helps
        r = minimize(f, y, method="Nelder-Mead",
                     options=dict(initial_simplex=y + simplex, xatol=1e-7, fatol=1e-10, maxfev=20000))
        better = r.fun < fy - 1e-9 * (1 + abs(fy)) if np.isfinite(fy) else True
        if r.fun < fy:
            y, fy = r.x, r.fun
        if not better:
            break
    return X2 + W @ y, time.perf_counter() - t0


def run_local(tr, sample):
    """Local baseline on the points in `sample`: {norm: (costs, times, in_front)} arrays over sample."""
    out = {n: (np.full(len(sample), np.nan), np.full(len(sample), np.nan), np.zeros(len(sample), bool))
           for n, _ in NORMS}
    for i, j in enumerate(sample):
        P, x = tr.P[j], tr.x[j]
        X2, t2 = local_point(P, tr.Pn[j], x, tr.xn[j])
        if X2 is None:
            continue
        for n, _ in NORMS:
            X, t = (X2, t2) if n == "L2_L2" else (lambda r: (r[0], t2 + r[1]))(robust_point(n, P, x, X2))
            c, ts, front = out[n]
            c[i], ts[i], front[i] = point_cost(n, P, x, X), t, bool(np.all(project(P, X)[1] > 0))
    return out


# ----- ours ------------------------------------------------------------------------------------

def run_ours(ds, norm_code, threads, cols=None):
    x = ds.points2d if cols is None else [np.ascontiguousarray(v[:, cols]) for v in ds.points2d]
    p = globalopt.Params(norm=norm_code, numThreads=threads)
    t0 = time.perf_counter()
    X, rep = globalopt.triangulatePoints(x, ds.Ps, p)
    return np.asarray(X), rep, time.perf_counter() - t0


def check_ours(tr, norm, X, rep, cols):
    """Recost every usable point; returns (#NaN costs, max relative |itemCost − recost|, #usable)."""
    cost = np.asarray(rep.itemCost, dtype=float)
    st = np.asarray(rep.itemStatus)
    nan = int(np.sum(np.isnan(cost)))
    worst, usable = 0.0, 0
    for i, j in enumerate(cols):
        if st[i] not in USABLE or not np.all(np.isfinite(X[:, i])):
            continue
        usable += 1
        c = point_cost(norm, tr.P[j], tr.x[j], X[:, i])
        worst = max(worst, abs(c - cost[i]) / (1 + abs(c)))
    return nan, worst, usable


# ----- SCIP ------------------------------------------------------------------------------------

def scip_point(P, x, X0, ub, time_limit=SCIP_TIME_LIMIT):
    """Global L2_L2 triangulation of one point by SCIP as a nonconvex QCQP (see the docstring)."""
    import pyscipopt

    m = pyscipopt.Model()
    m.hideOutput()
    m.setParam("limits/gap", 0.01)
    m.setParam("limits/time", time_limit)
    m.setParam("lp/threads", 1)
    m.setParam("parallel/maxnthreads", 1)
    Xh0 = np.append(X0, 1.0)
    Pn = P / (P[:, 2] @ Xh0)[:, None, None]  # positive scale: g_k(X0) = 1, residuals unchanged
    C = np.array([np.linalg.svd(Pk)[2][-1] for Pk in P])
    C = C[:, :3] / C[:, 3:]
    rho = float(np.min(np.linalg.norm(C - X0, axis=1)))
    h = 0.5 * rho
    X = [m.addVar(f"X{i}", lb=X0[i] - h, ub=X0[i] + h) for i in range(3)]
    rb = 1.5 * np.sqrt(ub) + 1.0
    t = m.addVar("t", lb=0.0, ub=1.5 * ub + 1.0)
    rs = []
    for k, Pk in enumerate(Pn):
        a3 = Pk[2]
        glo = max(1e-6, a3[3] + sum(a3[i] * X0[i] - abs(a3[i]) * h for i in range(3)))
        ghi = max(glo, a3[3] + sum(a3[i] * X0[i] + abs(a3[i]) * h for i in range(3)))
        g = m.addVar(f"g{k}", lb=glo, ub=ghi)
        m.addCons(g == a3[3] + pyscipopt.quicksum(a3[i] * X[i] for i in range(3)))
        for c in range(2):
            a = Pk[c] - x[k, c] * a3
            r = m.addVar(f"r{k}_{c}", lb=-rb, ub=rb)
            m.addCons(r * g == a[3] + pyscipopt.quicksum(a[i] * X[i] for i in range(3)))
            rs.append(r)
    m.addCons(pyscipopt.quicksum(r * r for r in rs) <= t)
    m.setObjective(t, "minimize")
    m.optimize()
    res = dict(time=m.getSolvingTime(), status=m.getStatus(), dual=m.getDualbound(), primal=np.inf,
               cost=np.inf)
    if m.getNSols() > 0:
        s = m.getBestSol()
        Xs = np.array([m.getSolVal(s, v) for v in X])
        res.update(primal=m.getObjVal(), cost=point_cost("L2_L2", P, x, Xs))
    return res


def run_scip(tr, cols, local_X):
    out = []
    for j, X0 in zip(cols, local_X):
        ub = point_cost("L2_L2", tr.P[j], tr.x[j], X0)
        out.append(scip_point(tr.P[j], tr.x[j], X0, ub))
    return out


# ----- main ------------------------------------------------------------------------------------

def ms(x):
    return f"{1e3 * x:9.3f}"


def main():
    global USABLE
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="dinosaur324 + corridor, L2_L2, SCIP on 30 points")
    ap.add_argument("--scip-points", type=int, default=None, help="SCIP sample size (200; --quick 30)")
    ap.add_argument("--local-sample", type=int, default=0, help="run the local baseline on N points per set")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    USABLE = {globalopt.STATUS_OPTIMAL, globalopt.STATUS_ITERATION_LIMIT, globalopt.STATUS_TIME_LIMIT,
              globalopt.STATUS_NUMERICAL_ERROR}
    t_start = time.time()

    sets = [D.load_dinosaur(), D.load_dinosaur(subset="324"), D.load_corridor()]
    norms = NORMS
    n_scip = args.scip_points if args.scip_points is not None else (30 if args.quick else 200)
    if args.quick:
        sets, norms = sets[1:], NORMS[:1]
    dino = D.load_dinosaur()
    # Warm up before timing anything (page-in, thread pool, first-call work).
    run_ours(sets[-1], globalopt.NORM_L2_L2, 1, cols=np.arange(5))

    rows, extras, nan_total = [], [], 0
    for ds in sets:
        tr = Tracks(ds)
        n = len(tr)
        if args.local_sample and args.local_sample < n:
            sample = np.sort(np.random.default_rng(SCIP_SEED + n).choice(n, args.local_sample, replace=False))
        else:
            sample = np.arange(n)
        t0 = time.time()
        local = run_local(tr, sample)
        print(f"  {ds.name}: local baseline on {len(sample)} points ({time.time() - t0:.0f} s)",
              file=sys.stderr, flush=True)
        for name, code in norms:
            X, rep, wall = run_ours(ds, code, 1)
            st = np.asarray(rep.itemStatus)
            cost = np.asarray(rep.itemCost, dtype=float)
            lb = np.asarray(rep.itemLowerBound, dtype=float)
            tt = np.asarray(rep.itemTime, dtype=float)
            nan, mismatch, usable = check_ours(tr, name, X, rep, np.arange(n))
            nan_total += nan
            lc, lt, front = local[name]
            oc, olb = cost[sample], lb[sample]
            both = np.isfinite(oc) & np.isfinite(lc)
            worse = both & front & (oc > lc + WORSE_REL * (1 + lc))
            better = both & front & (oc < lc - WORSE_REL * (1 + lc))
            lbv = both & front & (olb > lc * (1 + 1e-6) + 1e-9)
            row = {
                "name": ds.name, "norm": name, "points": n,
                "certified_fraction": float(np.mean(st == globalopt.STATUS_OPTIMAL)),
                "median_s": median(tt), "mean_s": float(np.mean(tt)), "p99_s": float(np.percentile(tt, 99)),
                "mean_iterations": float(np.mean(rep.itemIterations)),
                "mean_socp_solves": float(np.mean(rep.itemSocpSolves)),
                "local_median_s": median(lt),
                "ratio_to_local": median(lt) / median(tt),
                "worse_than_local": int(worse.sum()),
                "mean_cost": float(np.mean(oc[both])), "local_mean_cost": float(np.mean(lc[both])),
            }
            if len(sample) < n:
                row["local_sample"] = int(len(sample))
            rows.append(row)
            statuses = {int(s): int(c) for s, c in zip(*np.unique(st, return_counts=True))}
            worst = np.argsort(-(oc - lc) / (1 + lc))[:3] if worse.any() else []
            extras.append(dict(wall=wall, nan=nan, mismatch=mismatch, usable=usable, statuses=statuses,
                               better=int(better.sum()), behind=int(np.sum(~front & np.isfinite(lc))),
                               lbv=int(lbv.sum()), brief=rep.brief(),
                               worst=[(int(ds.track_ids[sample[i]]), float(oc[i]), float(lc[i]),
                                       int(st[sample[i]])) for i in worst if worse[i]]))
            print(f"  {ds.name} {name}: {wall:.1f} s wall, certified {row['certified_fraction']:.3f} "
                  f"({time.time() - t_start:.0f} s)", file=sys.stderr, flush=True)

    # SCIP on a seeded sample of dinosaur tracks, against ours on the same points in one batch.
    tr = Tracks(dino)
    cols = np.sort(np.random.default_rng(SCIP_SEED).choice(len(tr), n_scip, replace=False))
    locX = [local_point(tr.P[j], tr.Pn[j], tr.x[j], tr.xn[j])[0] for j in cols]
    keep = [i for i, X0 in enumerate(locX) if X0 is not None]
    cols, locX = cols[keep], [locX[i] for i in keep]
    t0 = time.time()
    scip = run_scip(tr, cols, locX)
    print(f"  SCIP on {len(cols)} dinosaur points ({time.time() - t0:.0f} s)", file=sys.stderr, flush=True)
    X, rep, _ = run_ours(dino, globalopt.NORM_L2_L2, 1, cols=cols)
    oc = np.asarray(rep.itemCost, dtype=float)
    olb = np.asarray(rep.itemLowerBound, dtype=float)
    nan_total += int(np.sum(np.isnan(oc)))
    sc = np.array([s["cost"] for s in scip])
    scip_med, ours_med = median([s["time"] for s in scip]), median(rep.itemTime)
    scip_out = {"points": int(len(cols)), "median_s": scip_med, "ours_median_s": ours_med,
                "ratio_to_scip": scip_med / ours_med,
                "worse_than_scip": int(np.sum(oc > sc * (1 + WORSE_REL) + 1e-9))}
    scip_extra = dict(
        statuses={s: sum(1 for r in scip if r["status"] == s) for s in sorted({r["status"] for r in scip})},
        better=int(np.sum(oc < sc * (1 - WORSE_REL) - 1e-9)),
        lbv=int(np.sum(olb > sc * (1 + 1e-6) + 1e-9)),
        scip_dual_above_ours=int(np.sum(np.array([s["dual"] for s in scip]) > oc * (1 + 1e-6) + 1e-9)),
        scip_mean_s=float(np.mean([s["time"] for s in scip])),
        worst=[(int(cols[i]), float(oc[i]), float(sc[i])) for i in np.argsort(-(oc - sc) / (1 + sc))[:3]
               if oc[i] > sc[i] * (1 + WORSE_REL) + 1e-9])

    # Threads: the whole dinosaur (324 with --quick) L2_L2 batch, 1 vs 2 threads, best of three each.
    tds = sets[0] if args.quick else dino
    walls = {1: [], 2: []}
    load = os.getloadavg()[0]  # other work on the machine distorts this ratio most: printed with it
    for _ in range(3):
        for th in (1, 2):
            walls[th].append(run_ours(tds, globalopt.NORM_L2_L2, th)[2])
    speedup = min(walls[1]) / min(walls[2])

    # ----- table -----
    print(f"\nTriangulation benchmark — certified (relTol 1 %, numThreads 1) vs DLT + local polish "
          f"(Python/scipy); per-point times, ms")
    hdr = (f"{'dataset':12s} {'norm':5s} {'pts':>5s} {'cert':>6s} {'median':>9s} {'mean':>9s} {'p99':>9s} "
           f"{'iter':>6s} {'socp':>6s} {'local':>9s} {'×local':>7s} {'worse':>5s} {'better':>6s} "
           f"{'cost':>10s} {'local':>10s}")
    print(hdr)
    print("-" * len(hdr))
    for r, e in zip(rows, extras):
        print(f"{r['name']:12s} {r['norm']:5s} {r['points']:5d} {r['certified_fraction']:6.3f} "
              f"{ms(r['median_s'])} {ms(r['mean_s'])} {ms(r['p99_s'])} {r['mean_iterations']:6.1f} "
              f"{r['mean_socp_solves']:6.1f} {ms(r['local_median_s'])} {r['ratio_to_local']:7.2f} "
              f"{r['worse_than_local']:5d} {e['better']:6d} {r['mean_cost']:10.4f} "
              f"{r['local_mean_cost']:10.4f}")
    print("\nchecks and details per row")
    for r, e in zip(rows, extras):
        print(f"  {r['name']} {r['norm']}: statuses {e['statuses']}, NaN costs {e['nan']}, "
              f"recost mismatch {e['mismatch']:.1e} over {e['usable']} usable, LB above local cost "
              f"{e['lbv']}, local behind a camera {e['behind']}, batch wall {e['wall']:.2f} s"
              + (f", local on a sample of {r['local_sample']}" if "local_sample" in r else ""))
        for tid, c, lc_, s in e["worst"]:
            print(f"      worse than local: track {tid}: ours {c:.6g} (status {s}) vs local {lc_:.6g}")
        print(f"      {e['brief']}")
    print(f"\nSCIP ({scip_out['points']} dinosaur tracks, L2_L2, gap 1 %, box around the local point): "
          f"median {ms(scip_out['median_s'])} ms (mean {ms(scip_extra['scip_mean_s'])}), ours "
          f"{ms(scip_out['ours_median_s'])} ms, ×SCIP {scip_out['ratio_to_scip']:.1f}; ours worse "
          f"{scip_out['worse_than_scip']}, better {scip_extra['better']}, our LB above SCIP's cost "
          f"{scip_extra['lbv']}, SCIP dual bound above our cost {scip_extra['scip_dual_above_ours']}; "
          f"SCIP statuses {scip_extra['statuses']}")
    for tid, c, s in scip_extra["worst"]:
        print(f"      worse than SCIP: track {tid}: ours {c:.6g} vs SCIP {s:.6g}")
    print(f"threads: {tds.name} L2_L2 batch wall 1 thread {min(walls[1]):.2f} s, 2 threads "
          f"{min(walls[2]):.2f} s: speedup {speedup:.2f} ({os.cpu_count()} CPUs, load average {load:.1f} "
          "before the runs)")
    print("medians (ms): " + ", ".join(f"{r['name']}/{r['norm']} {1e3 * r['median_s']:.2f}" for r in rows))
    print(f"\ntotal {time.time() - t_start:.0f} s")

    out = pathlib.Path(args.out) if args.out else \
        pathlib.Path(os.environ.get("GLOBALOPT_BENCH_DIR", ROOT / "build/bench")) / "triangulation.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    result = {"datasets": rows, "scip": scip_out, "threads2_speedup": speedup}
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {out}")
    if nan_total:
        print(f"FAILED: {nan_total} certified cost(s) are NaN", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
