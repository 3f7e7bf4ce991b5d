"""The experiments of Kahl et al., "Practical Global Optimization for Multiview Geometry" (IJCV 2008),
§6, with globalopt: the tables printed next to the paper's numbers, the figures written as PNG files.

    PYTHONPATH=build/python python3 samples/paper_experiments.py [--trials N] [--out DIR] [--only real|synthetic]

Real data (Tables 3–5), data/ of this project (see data/README.md): the Oxford dinosaur's 324-track
subset (36 views; ``globalopt.datasets.load_dinosaur("324")``) and the corridor (11 views, 737 tracks).
Triangulation of every track from the given cameras, and resection of every camera from the given 3D
points it sees. "Bundle" is the local method the paper compares with: a linear start (normalised DLT)
refined by Levenberg–Marquardt on the L2 reprojection error — written here in numpy, so that the
sample needs nothing but globalopt, OpenCV and numpy. Reprojection errors are RMS per point (or per
camera) in pixels, then mean and standard deviation over points (cameras), as in the paper's Table 3.

Synthetic data (Figures 4–7), the paper's setups as its text gives them; where it leaves a number out,
the choice is stated in the figure's title: focal length 500 px, points uniform in [−1, 1]³, mean over
the trials (200 in the paper, --trials). Figure 5's noise is the paper's 0.01 and 0.1 (one coordinate
of one image perturbed by ± that) in units of 100 px, so 1 px and ± 10 px.

A triangulation optimum can be a point at infinity (three cameras on one axis, Figure 4: every
direction projects to one image point in all of them); its 3D point is NaN, its report says so, and it
is left out of the means and counted. globalopt answers are certified to relTol (1 % unless the figure varies it); the sample counts those
that are not, with their report's status and message. Near-minimal resections (6 points for 11
unknowns) at high noise can have no optimum at all: the infimum is approached by cameras converging to
a degenerate one centred on a data point, and globalopt says so with a NUMERICAL_ERROR ("the γ-region
is not contained in any trial box") rather than a certificate. The local method, for its part, can
return a "camera" with points on both sides of it (counted in Figure 6's line).
"""

import argparse
import collections
import pathlib
import sys
import time

import cv2
import numpy as np

import globalopt as g
from globalopt import datasets

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import chart  # noqa: E402  (samples/chart.py: line charts drawn with cv2)

NORMS = [("L2_L2", g.NORM_L2_L2), ("L2_L1", g.NORM_L2_L1), ("L1_L1", g.NORM_L1_L1)]
F = 500.0
uncertified = collections.Counter()  # (experiment, norm, status: message) → count


def tally(exp, norm_name, statuses, messages=None):
    """Counts the answers that are not certified (status ≠ OPTIMAL), by their report's message."""
    names = {getattr(g, n): n for n in dir(g) if n.startswith("STATUS_")}
    for k, st in enumerate(np.atleast_1d(statuses)):
        if st != g.STATUS_OPTIMAL:
            msg = messages[k] if messages is not None else ""
            uncertified[(exp, norm_name, "%s: %s" % (names.get(int(st), st), msg))] += 1


def in_front(P, X):
    """Every point of X (3×N) has the same sign of depth P₃·X̃ (a projective camera sees them all)."""
    d = P[2, :3] @ X + P[2, 3]
    return bool(np.all(d > 0) or np.all(d < 0))


def params(norm, rel_tol=0.01):
    return g.Params(norm=norm, relTol=rel_tol, numThreads=1)


# --- geometry and the local ("bundle") baseline ------------------------------------------------------

def project(P, X):
    """P 3×4, X 3×N → 2×N."""
    x = P[:, :3] @ X + P[:, 3:4]
    return x[:2] / x[2]


def look_at(centre, target=np.zeros(3), f=F):
    z = target - centre
    z /= np.linalg.norm(z)
    up = np.array([0.0, 1.0, 0.0]) if abs(z[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    x = np.cross(up, z)
    x /= np.linalg.norm(x)
    R = np.vstack([x, np.cross(z, x), z])
    K = np.diag([f, f, 1.0])
    return K @ np.hstack([R, (-R @ centre)[:, None]])


def rms(residuals):
    """residuals 2×N → √(mean ‖r‖²)."""
    return float(np.sqrt(np.mean(np.sum(residuals ** 2, axis=0))))


def _lm(fun, x0, iters=100):
    """Levenberg–Marquardt on ‖fun(x)‖² with a forward-difference Jacobian; never worse than x0."""
    x = np.array(x0, dtype=np.float64)
    r = fun(x)
    cost, lam = float(r @ r), 1e-3
    for _ in range(iters):
        J = np.empty((r.size, x.size))
        for k in range(x.size):
            h = 1e-7 * (1 + abs(x[k]))
            xh = x.copy()
            xh[k] += h
            J[:, k] = (fun(xh) - r) / h
        A, b = J.T @ J, J.T @ r
        improved = False
        while lam < 1e10:
            step = np.linalg.solve(A + lam * np.diag(np.maximum(np.diag(A), 1e-12)), -b)
            rn = fun(x + step)
            cn = float(rn @ rn)
            if np.isfinite(cn) and cn < cost:
                gain = cost - cn
                x, r, cost, lam, improved = x + step, rn, cn, max(lam / 10, 1e-12), True
                break
            lam *= 10
        if not improved or gain <= 1e-14 * (1 + cost):
            break
    return x


def bundle_point(Ps, xs):
    """Triangulation: N-view DLT, then LM. xs: list of 2-vectors (one per P)."""
    A = []
    for P, x in zip(Ps, xs):
        A.append(x[0] * P[2] - P[0])
        A.append(x[1] * P[2] - P[1])
    A = np.asarray(A)
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    Xh = np.linalg.svd(A)[2][-1]
    X0 = Xh[:3] / Xh[3] if abs(Xh[3]) > 1e-12 else Xh[:3] * 1e6

    def fun(X):
        return np.concatenate([project(P, X[:, None])[:, 0] - x for P, x in zip(Ps, xs)])

    return _lm(fun, X0)


def bundle_camera(X, x):
    """Resection: normalised DLT (Hartley conditioning), then LM on the 11 degrees of freedom of P
    (a basis of the complement of P itself, so that the scale is fixed). X 3×N, x 2×N."""
    def cond(p):
        c = p.mean(axis=1, keepdims=True)
        s = np.sqrt(p.shape[0]) / np.mean(np.linalg.norm(p - c, axis=0))
        T = np.eye(p.shape[0] + 1)
        T[:-1, :-1] *= s
        T[:-1, -1] = -s * c[:, 0]
        return T

    T3, T2 = cond(X), cond(x)
    Xn = (T3 @ np.vstack([X, np.ones(X.shape[1])]))
    xn = (T2 @ np.vstack([x, np.ones(x.shape[1])]))
    rows = []
    for k in range(X.shape[1]):
        Xk, (u, v, _) = Xn[:, k], xn[:, k]
        rows.append(np.r_[Xk, np.zeros(4), -u * Xk])
        rows.append(np.r_[np.zeros(4), Xk, -v * Xk])
    p = np.linalg.svd(np.asarray(rows))[2][-1]
    P0 = np.linalg.inv(T2) @ np.vstack([p[:4], p[4:8], p[8:]]) @ T3
    P0 /= np.linalg.norm(P0)
    if np.median(P0[2, :3] @ X + P0[2, 3]) < 0:  # points in front
        P0 = -P0
    basis = np.linalg.svd(P0.reshape(1, 12))[2][1:]  # 11 directions orthogonal to P0

    def fun(d):
        P = P0 + (d @ basis).reshape(3, 4)
        return (project(P, X) - x).ravel()

    d = _lm(fun, np.zeros(11))
    return P0 + (d @ basis).reshape(3, 4)


# --- real data: Tables 3–5 -------------------------------------------------------------------------

PAPER_T3 = {  # Table 3, px: (mean, std) for Bundle, L2_L2, L2_L1, L1_L1
    "dinosaur triangulation": [(0.30, 0.14), (0.30, 0.14), (0.18, 0.09), (0.22, 0.11)],
    "corridor triangulation": [(0.21, 0.16), (0.21, 0.16), (0.13, 0.13), (0.15, 0.12)],
    "dinosaur resection": [(0.33, 0.04), (0.33, 0.04), (0.34, 0.04), (0.34, 0.04)],
    "corridor resection": [(0.28, 0.05), (0.28, 0.05), (0.28, 0.05), (0.28, 0.05)],
}
PAPER_T4 = {  # Table 4: branch-and-bound iterations (mean, std), L2_L2, L2_L1, L1_L1
    "dinosaur triangulation": [(1.2, 1.5), (1.0, 0.2), (6.7, 3.4)],
    "corridor triangulation": [(8.9, 9.4), (27.4, 26.3), (25.9, 27.4)],
    "dinosaur resection": [(49.8, 40.1), (84.4, 53.4), (54.9, 42.9)],
    "corridor resection": [(39.9, 2.9), (49.2, 20.6), (47.9, 7.9)],
}
PAPER_T5 = {  # Table 5: seconds (mean, std), Bundle, L2_L2, L2_L1, L1_L1 (MATLAB, 3 GHz PC)
    "dinosaur triangulation": [(1.0, 0.4), (5.5, 4.5), (12.1, 4.0), (17.0, 9.9)],
    "corridor triangulation": [(1.0, 0.6), (18.7, 17.7), (51.0, 47.3), (46.4, 51.6)],
    "dinosaur resection": [(4.0, 3.0), (273.1, 192.3), (640.0, 554.1), (312.8, 304.9)],
    "corridor resection": [(38.3, 15.7), (1433.5, 348.0), (1271.6, 608.1), (1122.7, 565.0)],
}


def _ms(values):
    v = np.asarray(values, dtype=np.float64)
    return float(np.mean(v)), float(np.std(v))


def real_triangulation(ds):
    """Per method: per-point RMS (px), B&B iterations and seconds per point."""
    def point_rms(X):  # √(mean over the views that see it of ‖r‖²), per point
        return np.sqrt(np.nanmean(datasets.reprojection_errors(ds.Ps, ds.points2d, X) ** 2, axis=0))

    seen = [np.isfinite(x[0]) for x in ds.points2d]
    Xb, t_b = np.empty((3, ds.n_points)), []
    for j in range(ds.n_points):
        views = [k for k in range(ds.n_views) if seen[k][j]]
        t0 = time.perf_counter()
        Xb[:, j] = bundle_point([ds.Ps[k] for k in views], [ds.points2d[k][:, j] for k in views])
        t_b.append(time.perf_counter() - t0)
    out = {"Bundle": (point_rms(Xb), None, t_b)}
    for name, norm in NORMS:
        X, rep = g.triangulatePoints(ds.points2d, ds.Ps, params(norm))
        tally("%s triangulation" % ds.name, name, rep.itemStatus, rep.itemMessage)
        out[name] = (point_rms(X), rep.itemIterations, rep.itemTime)
    return out


def real_resection(ds):
    """Per method: per-camera RMS (px), B&B iterations and seconds per camera."""
    X3 = ds.points3d_reference
    out = {"Bundle": ([], None, [])}
    for name, _ in NORMS:
        out[name] = ([], [], [])
    for P_ref, x in zip(ds.Ps, ds.points2d):
        seen = np.isfinite(x[0]) & np.all(np.isfinite(X3), axis=0)
        if seen.sum() < 12:  # only with --max-tracks: every camera of the full sets sees hundreds
            continue
        Xs, xs = X3[:, seen], x[:, seen]
        t0 = time.perf_counter()
        P = bundle_camera(Xs, xs)
        out["Bundle"][2].append(time.perf_counter() - t0)
        out["Bundle"][0].append(rms(project(P, Xs) - xs))
        for name, norm in NORMS:
            M, rep = g.estimateProjectionGlobal(np.ascontiguousarray(Xs.T), np.ascontiguousarray(xs.T), params(norm))
            tally("%s resection" % ds.name, name, rep.status, [rep.message])
            out[name][0].append(rms(project(M, Xs) - xs) if M is not None else np.nan)
            out[name][1].append(rep.iterations)
            out[name][2].append(rep.timeTotal)
    return out


def _table(results, title, methods, paper, column, cell, width):
    """One table: per experiment, per method, cell(mean, std, paper mean, paper std) of results' column."""
    print("\n" + title)
    print("%-24s" % "experiment" + "".join("%-*s" % (width, m) for m in methods))
    for exp, res in results.items():
        cells = [cell(*_ms(res[m][column]), *paper[exp][k]) for k, m in enumerate(methods)]
        print("%-24s" % exp + "".join("%-*s" % (width, c) for c in cells))


def print_tables(results):
    methods = ["Bundle"] + [n for n, _ in NORMS]
    _table(results, "Table 3: reprojection error, px (RMS per point/camera: mean ± std); paper in brackets",
           methods, PAPER_T3, 0, lambda mu, sd, pm, ps: "%.2f ± %.2f [%.2f ± %.2f]" % (mu, sd, pm, ps), 27)
    _table(results, "Table 4: branch-and-bound iterations (splits), mean ± std; paper in brackets",
           methods[1:], PAPER_T4, 1, lambda mu, sd, pm, ps: "%.1f ± %.1f [%.1f ± %.1f]" % (mu, sd, pm, ps), 27)
    _table(results, "Table 5: time per point/camera, ms, mean ± std; paper in brackets, s (MATLAB), and the ratio",
           methods, PAPER_T5, 2,
           lambda mu, sd, pm, ps: "%.2f ± %.2f [%.1f ± %.1f s] ×%.0f" % (1e3 * mu, 1e3 * sd, pm, ps, pm / mu), 43)


def _first(ds, n):
    """The dataset with its first n tracks (all when n is None)."""
    if n is None:
        return ds
    ref = None if ds.points3d_reference is None else ds.points3d_reference[:, :n]
    return datasets.Dataset(ds.name, ds.Ps, [x[:, :n] for x in ds.points2d], ds.track_ids[:n], ref)


def run_real(out_dir, max_tracks=None):
    dino, corr = datasets.load_dinosaur("324"), datasets.load_corridor()
    results = {}
    for ds in (_first(dino, max_tracks), _first(corr, max_tracks)):
        t0 = time.perf_counter()
        results["%s triangulation" % ds.name.replace("324", "")] = real_triangulation(ds)
        results["%s resection" % ds.name.replace("324", "")] = real_resection(ds)
        print("  %s: %.1f s" % (ds.name, time.perf_counter() - t0), flush=True)
    print_tables(results)
    panels = []
    for exp in ("dinosaur resection", "corridor resection"):
        series = [(m, np.arange(len(results[exp][m][2])), 1e3 * np.asarray(results[exp][m][2])) for m, _ in NORMS]
        panels.append(chart.panel("%s: time per camera (paper: %.0f s, L2_L2)" % (exp, PAPER_T5[exp][1][0]),
                                  "camera", "ms", series, logy=True))
    for exp in ("dinosaur triangulation", "corridor triangulation"):
        series = []
        for m, _ in NORMS:
            t = np.sort(1e3 * np.asarray(results[exp][m][2]))
            series.append((m, 100.0 * np.arange(1, t.size + 1) / t.size, t))
        panels.append(chart.panel("%s: time per point, sorted" % exp, "% of points", "ms", series, logy=True))
    chart.save(out_dir / "tables_3_5_real_times.png", panels)
    return results


# --- synthetic data: Figures 4–7 --------------------------------------------------------------------

def _triangulation_trials(rng, Ps, sigma, trials, half=1.0, outlier=None):
    X = rng.uniform(-half, half, (3, trials))
    obs = [project(P, X) + sigma * rng.normal(size=(2, trials)) for P in Ps]
    if outlier is not None:  # one coordinate of the first image, ± outlier
        obs[0][0] += outlier * rng.choice([-1.0, 1.0], trials)
    return X, obs


def _triangulation_compare(exp, Ps, X, obs, rel_tol=0.01):
    """Per method: RMS reprojection (px), 3D error and L2 cost per trial."""
    T = X.shape[1]
    out = {}
    Xb = np.stack([bundle_point(Ps, [o[:, j] for o in obs]) for j in range(T)], axis=1)
    out["Bundle"] = Xb
    reports = {}
    for name, norm in NORMS:
        Xg, rep = g.triangulatePoints(obs, Ps, params(norm, rel_tol))
        tally(exp, name, rep.itemStatus, rep.itemMessage)
        out[name] = Xg
        reports[name] = rep
    metrics = {}
    for m, Xm in out.items():
        # NaN where globalopt's optimum is a point at infinity (its report says so): left out of the
        # means, counted by the caller.
        res = [np.stack([project(P, Xm[:, j:j + 1])[:, 0] - o[:, j] for P, o in zip(Ps, obs)], axis=1) for j in range(T)]
        metrics[m] = (np.array([rms(r) for r in res]), np.linalg.norm(Xm - X, axis=0),
                      np.array([float(np.sum(r ** 2)) for r in res]))
    return metrics, reports


def _at_infinity(met):
    return {m: int(np.sum(~np.isfinite(v[0]))) for m, v in met.items() if np.any(~np.isfinite(v[0]))}


def fig4(rng, trials, out_dir):
    Ps = [look_at(np.array([0.0, 0.0, -d])) for d in (5.0, 6.0, 7.0)]
    sigmas = [0.5, 1.0, 2.0, 4.0, 8.0]
    rep_err, err3d, better, infinite = {}, {}, [], {}
    for s in sigmas:
        X, obs = _triangulation_trials(rng, Ps, s, trials)
        met, reps = _triangulation_compare("Figure 4", Ps, X, obs)
        for m, (r, e, _) in met.items():
            rep_err.setdefault(m, []).append(np.nanmean(r))
            err3d.setdefault(m, []).append(np.nanmedian(e))
        for m, n in _at_infinity(met).items():
            infinite[m] = infinite.get(m, 0) + n
        # The certified cost from the report (an optimum at infinity has one too: its direction's).
        better.append(100.0 * np.mean(reps["L2_L2"].itemCost < met["Bundle"][2] * (1 - 1e-6)))
    names = ["Bundle"] + [n for n, _ in NORMS]
    chart.save(out_dir / "fig4_forward_motion.png", [
        chart.panel("Fig. 4a: 3 cameras on a line (5, 6, 7)", "noise sigma (px)", "RMS reprojection (px)",
                    [(m, sigmas, rep_err[m]) for m in names]),
        chart.panel("Fig. 4b: 3D error (median: Bundle's mean is ~1e9)", "noise sigma (px)", "median 3D error",
                    [(m, sigmas, err3d[m]) for m in names], logy=True),
        chart.panel("Fig. 4c: L2_L2 below Bundle", "noise sigma (px)", "% of trials", [("L2_L2 < Bundle", sigmas, better)]),
    ])
    print("Figure 4 (forward motion): sigma %s; %% of trials where certified L2_L2 < Bundle: %s; optima at "
          "infinity (left out of the means): %s" % (sigmas, ["%.1f" % b for b in better], infinite or "none"))


def fig5(rng, trials, out_dir):
    counts = list(range(2, 11))
    rep_err, err3d = {}, {}
    for n in counts:
        Ps = [look_at(2.0 * np.array([np.sin(a), 0.0, -np.cos(a)])) for a in np.radians(10.0 * np.arange(n))]
        X, obs = _triangulation_trials(rng, Ps, 1.0, trials, outlier=10.0)
        met, _ = _triangulation_compare("Figure 5", Ps, X, obs)
        for m, (r, e, _) in met.items():
            rep_err.setdefault(m, []).append(np.nanmean(r))
            err3d.setdefault(m, []).append(np.nanmean(e))
    names = ["Bundle"] + [n for n, _ in NORMS]
    chart.save(out_dir / "fig5_outlier.png", [
        chart.panel("Fig. 5a: one outlier (+-10 px), sigma 1 px", "cameras (10 deg apart, r = 2)", "RMS reprojection (px)",
                    [(m, counts, rep_err[m]) for m in names]),
        chart.panel("Fig. 5b: 3D error", "cameras", "mean 3D error", [(m, counts, err3d[m]) for m in names], logy=True),
    ])
    print("Figure 5 (one outlier): 3D error at %d cameras: %s" % (counts[-1], {m: "%.4f" % err3d[m][-1] for m in names}))


def _resection_trials(rng, n_points, sigma, trials):
    for _ in range(trials):
        c = rng.normal(size=3)
        P = look_at(2.0 * c / np.linalg.norm(c))
        X = rng.uniform(-1, 1, (3, n_points))
        yield X, project(P, X) + sigma * rng.normal(size=(2, n_points))


def fig6(rng, trials, out_dir):
    sigmas = [0.5, 1.0, 2.0, 4.0, 8.0]
    errs = {m: [] for m in ["Bundle"] + [n for n, _ in NORMS]}
    behind = 0
    for s in sigmas:
        acc = {m: [] for m in errs}
        for X, x in _resection_trials(rng, 6, s, trials):
            Pb = bundle_camera(X, x)
            behind += not in_front(Pb, X)
            acc["Bundle"].append(rms(project(Pb, X) - x))
            for name, norm in NORMS:
                M, rep = g.estimateProjectionGlobal(X.T.copy(), x.T.copy(), params(norm))
                tally("Figure 6", name, rep.status, [rep.message])
                acc[name].append(rms(project(M, X) - x) if M is not None else np.nan)
        for m in errs:
            errs[m].append(np.nanmean(acc[m]))
    chart.save(out_dir / "fig6_resection.png", [
        chart.panel("Fig. 6: resection, 6 points, camera 2 units away", "noise sigma (px)", "RMS reprojection (px)",
                    [(m, sigmas, v) for m, v in errs.items()])])
    print("Figure 6 (resection, 6 points): RMS at sigma %s: %s; Bundle answers that put some points behind "
          "the camera (lower cost, not a valid camera): %d of %d" % (sigmas[-1], {m: "%.3f" % v[-1] for m, v in errs.items()},
                                                                     behind, trials * len(sigmas)))


def fig7(rng, trials, out_dir):
    eps = [0.01, 0.02, 0.04, 0.06, 0.08, 0.1]
    Ps = [look_at(np.array([np.sin(a), 0.0, -np.cos(a)])) for a in np.radians(10.0 * np.arange(5) - 20.0)]
    sigma = 0.01 * 2 * F  # 1 % of an image 2f = 1000 px wide
    X, obs = _triangulation_trials(rng, Ps, sigma, trials, half=0.5)
    res = list(_resection_trials(rng, 6, sigma, trials))
    tri, sec = {}, {}
    for name, norm in NORMS:
        for e in eps:
            _, rep = g.triangulatePoints(obs, Ps, params(norm, e))
            tally("Figure 7 triangulation", name, rep.itemStatus, rep.itemMessage)
            tri.setdefault(name, []).append(1e3 * np.asarray(rep.itemTime))
            ts = []
            for Xr, xr in res:
                _, rr = g.estimateProjectionGlobal(Xr.T.copy(), xr.T.copy(), params(norm, e))
                tally("Figure 7 resection", name, rr.status, [rr.message])
                ts.append(1e3 * rr.timeTotal)
            sec.setdefault(name, []).append(np.asarray(ts))
    panels = []
    for what, data in (("triangulation, 5 cameras", tri), ("resection, 6 points", sec)):
        for stat, fn in (("mean", np.mean), ("median", np.median)):
            panels.append(chart.panel("Fig. 7: %s, %s time" % (what, stat), "tolerance eps (relative)", "ms",
                                      [(m, eps, [fn(v) for v in data[m]]) for m, _ in NORMS]))
    chart.save(out_dir / "fig7_tolerance_triangulation.png", panels[:2])
    chart.save(out_dir / "fig7_tolerance_resection.png", panels[2:])
    print("Figure 7 (tolerance): median ms at eps 0.01 → 0.1: triangulation %s; resection %s"
          % ({m: "%.2f → %.2f" % (np.median(v[0]), np.median(v[-1])) for m, v in tri.items()},
             {m: "%.2f → %.2f" % (np.median(v[0]), np.median(v[-1])) for m, v in sec.items()}))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=200, help="trials per point of a figure (paper: 200)")
    ap.add_argument("--out", default="paper_experiments", help="directory for the PNG files")
    ap.add_argument("--only", choices=["real", "synthetic"], help="run one half")
    ap.add_argument("--seed", type=int, default=2008)
    ap.add_argument("--max-tracks", type=int,
                    help="real data: only the first N tracks of each dataset, and the cameras that see >= 12 of them")
    a = ap.parse_args(argv)
    if a.trials < 1:
        ap.error("--trials must be >= 1, got %d" % a.trials)
    if a.max_tracks is not None and a.max_tracks < 1:
        ap.error("--max-tracks must be >= 1, got %d" % a.max_tracks)
    out_dir = pathlib.Path(a.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(a.seed)
    t0 = time.perf_counter()
    if a.only != "synthetic":
        run_real(out_dir, a.max_tracks)
    if a.only != "real":
        for fig in (fig4, fig5, fig6, fig7):
            fig(rng, a.trials, out_dir)
    print("\nanswers not certified: %d" % sum(uncertified.values()))
    for (exp, norm, why), n in sorted(uncertified.items()):
        print("  %-24s %-6s %4d  %s" % (exp, norm, n, why))
    print("figures in %s/; %.0f s" % (out_dir, time.perf_counter() - t0))
    return 0


if __name__ == "__main__":
    sys.exit(main())
