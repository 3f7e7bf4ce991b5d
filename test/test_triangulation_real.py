"""Real data (issue 3, "Done when"): every one of the 4983 Oxford dinosaur tracks and the 737
corridor points, under every norm, at relTol = 1 %, two threads.

- certified fraction 1.0 for L2_L2 and ≥ 0.99 for L2_L1 and L1_L1;
- LB ≤ cost for every point, and the reported cost is the true cost of the returned point, which is
  in front of every camera that sees it;
- never worse than a local method beyond 1e-6 relative (issue 3: worse_than_local = 0): for L2_L2,
  scipy's least_squares from the DLT point (the "bundle" baseline); for the robust norms, a
  Nelder–Mead polish under the norm (oracles.local_search.polish_many) from that least-squares
  point, or the DLT, least-squares or reference point themselves if better. Each candidate counts
  only where it is in front of every camera that sees the point.
"""

import time

import numpy as np
import pytest
from scipy.optimize import least_squares

import globalopt as g
from oracles import data
from oracles import geometry as G
from oracles import local_search as L

NORMS = {"L2_L2": g.NORM_L2_L2, "L2_L1": g.NORM_L2_L1, "L1_L1": g.NORM_L1_L1}
CERTIFIED = {"L2_L2": 1.0, "L2_L1": 0.99, "L1_L1": 0.99}
DATASETS = {"dinosaur": (lambda: data.load_dinosaur(), 4983), "corridor": (lambda: data.load_corridor(), 737)}


def _local_l2(Ps, xs):
    """Per point: DLT (H&Z §12.2) then scipy least_squares (LM) on the Euclidean point. Returns
    (X_dlt 4×M, X_ls 3×M) — NaN columns where a start is unusable."""
    M = xs[0].shape[1]
    obs = np.array([x.T for x in xs])  # (V, M, 2)
    P = np.array(Ps)
    Xd = np.full((4, M), np.nan)
    Xl = np.full((3, M), np.nan)
    for j in range(M):
        seen = np.flatnonzero(np.isfinite(obs[:, j, 0]))
        Pj, oj = P[seen], obs[seen, j]
        X = G.dlt(Pj, oj)
        Xd[:, j] = X
        if abs(X[3]) < 1e-12 * np.linalg.norm(X):
            continue

        def res(Y, Pj=Pj, oj=oj):
            y = Pj[:, :, :3] @ Y + Pj[:, :, 3]
            return (y[:, :2] / y[:, 2:3] - oj).ravel()

        def jac(Y, Pj=Pj):
            y = Pj[:, :, :3] @ Y + Pj[:, :, 3]
            J = (Pj[:, :2, :3] - (y[:, :2] / y[:, 2:3])[:, :, None] * Pj[:, 2:3, :3]) / y[:, 2:3, None]
            return J.reshape(-1, 3)

        r = least_squares(res, X[:3] / X[3], jac=jac, method="lm", xtol=1e-12, ftol=1e-12, gtol=1e-12)
        Xl[:, j] = r.x
    return Xd, Xl


@pytest.fixture(scope="module", params=list(DATASETS))
def dataset(request):
    load, n = DATASETS[request.param]
    ds = load()
    assert len(ds.points2d[0][0]) == n
    t0 = time.time()
    Xd, Xl = _local_l2(ds.Ps, ds.points2d)
    return request.param, ds, Xd, Xl, time.time() - t0


def _candidates_cost(ds, Xs, norm):
    """Cost under norm of each candidate point set (3×M or 4×M), +inf where not in front of every
    camera that sees the point (or not finite)."""
    out = []
    for X in Xs:
        X = np.asarray(X, dtype=np.float64)
        ok = np.all(np.isfinite(X), axis=0)
        c = np.full(X.shape[1], np.inf)
        if ok.any():
            sub = [x[:, ok] for x in ds.points2d]
            cc = G.cost(ds.Ps, sub, X[:, ok], norm)
            cc[~G.in_front(ds.Ps, sub, X[:, ok])] = np.inf
            c[ok] = cc
        out.append(c)
    return np.min(out, axis=0)


@pytest.mark.parametrize("norm", list(NORMS))
def test_real_data_every_point(dataset, norm):
    name, ds, Xd, Xl, t_local = dataset
    p = g.Params(norm=NORMS[norm], relTol=0.01, numThreads=2)
    t0 = time.time()
    X3, rep = g.triangulatePoints(ds.points2d, ds.Ps, p)
    elapsed = time.time() - t0
    M = X3.shape[1]
    status = np.asarray(rep.itemStatus)
    cost = np.asarray(rep.itemCost, dtype=float)
    lb = np.asarray(rep.itemLowerBound, dtype=float)
    certified = np.mean(status == g.STATUS_OPTIMAL)
    bad = np.flatnonzero(status != g.STATUS_OPTIMAL)
    print("\n%s %s: %d points in %.2f s (%.3f ms/point, 2 threads), certified %.4f, %d not: %s; "
          "local baseline %.2f s" % (name, norm, M, elapsed, 1e3 * elapsed / M, certified, bad.size,
                                     [(int(j), int(status[j]), rep.itemMessage[j]) for j in bad[:5]], t_local))
    assert certified >= CERTIFIED[norm], [(int(j), rep.itemMessage[j]) for j in bad[:10]]

    # The certificate: LB ≤ cost everywhere; the gap within tolerance where OPTIMAL.
    assert np.all(np.isfinite(lb[status == g.STATUS_OPTIMAL]))
    lb_bad = lb > cost * (1 + 1e-9) + 1e-12
    assert not lb_bad.any(), np.flatnonzero(lb_bad)[:10]
    opt = status == g.STATUS_OPTIMAL
    gap_bad = opt & (cost - lb > np.maximum(p.absTol, p.relTol * cost) * (1 + 1e-6) + 1e-12)
    assert not gap_bad.any(), np.flatnonzero(gap_bad)[:10]

    # Honest costs of points in front of every camera.
    finite = np.all(np.isfinite(X3), axis=0)
    assert np.all(finite[opt]) or np.sum(opt & ~finite) <= 0.001 * M  # points at infinity are rare
    sub = [x[:, finite] for x in ds.points2d]
    front = G.in_front(ds.Ps, sub, X3[:, finite])
    assert front.all(), np.flatnonzero(finite)[~front][:10]
    rec = G.cost(ds.Ps, sub, X3[:, finite], norm)
    rel = np.abs(rec - cost[finite]) / np.maximum(cost[finite], 1e-9)
    assert np.all(rel <= 1e-6), (np.flatnonzero(finite)[rel > 1e-6][:10], rel.max())

    # Never worse than the local method.
    if norm == "L2_L2":
        local = _candidates_cost(ds, [Xl], norm)
    else:
        t1 = time.time()
        Xp = L.polish_many(ds.Ps, ds.points2d, G.homogeneous(Xl), norm)
        t_local += time.time() - t1
        local = _candidates_cost(ds, [Xd, Xl, ds.points3d_reference, Xp], norm)
    usable = np.isfinite(local)
    assert usable.mean() > 0.95
    worse = usable & (cost > local * (1 + 1e-6) + 1e-12)
    print("%s %s: worse than local at %d of %d points (max excess %.3g relative); mean cost %.4g vs "
          "local %.4g (local method %.2f s)" % (name, norm, worse.sum(), usable.sum(),
                          np.max(np.where(usable, (cost - local) / np.maximum(local, 1e-12), -np.inf)),
                          cost[usable].mean(), local[usable].mean(), t_local))
    assert not worse.any(), [(int(j), cost[j], local[j]) for j in np.flatnonzero(worse)[:10]]
