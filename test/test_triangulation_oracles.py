"""Certified triangulation against oracles the project did not write (issue 3, DESIGN.md §9).

- Two views, L2_L2, 1000 random instances (normal, noisy up to σ = 10 px, short baselines,
  forward motion, distant points): cv2.correctMatches (Hartley–Sturm) and an exact search along the
  pencil of epipolar lines (test/oracles/two_view.py).
- The paper's §2 three-view example with three local minima.
- 3–20 views under all three norms against a multi-start local search (≥ 50 starts).
- Cheirality: instances whose unconstrained optimum lies behind a camera.
- The paper's §6.1 setups: forward motion (cameras at 5, 6, 7) and a circle with one outlier.

Every comparison is one-sided where the oracle is only an upper bound on the optimum (any feasible
point's cost), and uses the certificate's own tolerance max(absTol, relTol·cost) where the
certified method may legitimately be above the optimum. Random data is seeded from the test's name.
"""

import functools
import zlib

import numpy as np
import pytest

import globalopt as g
from oracles import geometry as G
from oracles import local_search as L
from oracles import scenes, two_view

NORMS = {"L2_L2": g.NORM_L2_L2, "L2_L1": g.NORM_L2_L1, "L1_L1": g.NORM_L1_L1}
FLOAT = 1e-9  # relative slack for floating-point evaluation of the same cost in two codes


def _rng(name):
    return np.random.default_rng(zlib.crc32(name.encode()))


def _params(norm="L2_L2", **kw):
    kw.setdefault("numThreads", 1)
    kw.setdefault("timeLimit", 60.0)  # a hang becomes STATUS_TIME_LIMIT, i.e. a failure with a message
    return g.Params(norm=NORMS[norm], **kw)


def _tol(p, cost):
    """The certificate's tolerance at a cost (which must be finite: an infinite cost is no result)."""
    assert np.isfinite(cost), cost
    return max(p.absTol, p.relTol * cost)


def _solve(xs, Ps, p):
    X3, rep = g.triangulatePoints([np.ascontiguousarray(x, dtype=np.float64) for x in xs],
                                  [np.ascontiguousarray(P, dtype=np.float64) for P in Ps], p)
    assert X3.shape == (3, xs[0].shape[1])
    for name in ("itemStatus", "itemCost", "itemLowerBound", "itemGap"):
        assert len(getattr(rep, name)) == xs[0].shape[1], name
    return X3, rep


def _check_report_invariants(Ps, xs, X3, rep, p, norm, cost_rtol=1e-6):
    """Per point: LB ≤ cost; the gap within tolerance when OPTIMAL; the cost is the true cost of
    the returned point (to cost_rtol), which is in front of every camera that sees it. Returns the
    costs recomputed from the returned points (NaN where the point is NaN)."""
    status = np.asarray(rep.itemStatus)
    cost = np.asarray(rep.itemCost, dtype=float)
    lb = np.asarray(rep.itemLowerBound, dtype=float)
    assert np.all(lb <= cost * (1 + FLOAT) + 1e-12), np.flatnonzero(lb > cost * (1 + FLOAT) + 1e-12)
    opt = status == g.STATUS_OPTIMAL
    for j in np.flatnonzero(opt):
        assert cost[j] - lb[j] <= _tol(p, cost[j]) * (1 + 1e-6) + 1e-12, (j, cost[j], lb[j])
    finite = np.all(np.isfinite(X3), axis=0)
    recomputed = np.full(X3.shape[1], np.nan)
    if finite.any():
        sub = [x[:, finite] for x in xs]
        recomputed[finite] = G.cost(Ps, sub, X3[:, finite], norm)
        front = G.in_front(Ps, sub, X3[:, finite])
        assert front.all(), np.flatnonzero(finite)[~front]
        rel = np.abs(recomputed[finite] - cost[finite]) / np.maximum(cost[finite], 1e-9)
        assert np.all(rel <= cost_rtol), (np.flatnonzero(finite)[rel > cost_rtol], rel.max())
    return recomputed


# --- two views, L2_L2: correctMatches and the exact pencil search ---------------------------

TWO_VIEW_KINDS = ("normal", "noisy", "short", "forward", "distant")
PAIRS_PER_KIND = 4
POINTS_PER_PAIR = 50  # 5 × 4 × 50 = 1000 instances


@pytest.fixture(scope="module")
def two_view_runs():
    rng = _rng("two_view_l2")
    p = _params("L2_L2")
    runs = []
    for kind in TWO_VIEW_KINDS:
        for _ in range(PAIRS_PER_KIND):
            P1, P2, depth, sigma = scenes.two_view_pair(rng, kind)
            Xt = scenes.points_in_view(rng, [P1, P2], POINTS_PER_PAIR, depth)
            x1, x2 = scenes.observe(rng, [P1, P2], Xt, sigma)
            X3, rep = _solve([x1, x2], [P1, P2], p)
            X4 = np.asarray(g.triangulatePoints(P1, P2, x1, x2), dtype=np.float64)
            F = G.fundamental_from_cameras(P1, P2)
            e1, e2, exact = two_view.optimal_corrections(F, x1, x2)
            _, exact_front = two_view.corrected_point_in_front(P1, P2, e1, e2)
            c1, c2, cm = two_view.correct_matches(P1, P2, x1, x2)
            cm_ok = np.isfinite(cm)  # cv2 returns NaN for some matches at the epipole (forward)
            cm_front = np.zeros_like(cm_ok)
            if cm_ok.any():
                _, cm_front[cm_ok] = two_view.corrected_point_in_front(P1, P2, c1[:, cm_ok], c2[:, cm_ok])
            runs.append(dict(kind=kind, sigma=sigma, P=(P1, P2), x=(x1, x2), X3=X3, X4=X4, rep=rep,
                             exact=exact, exact_front=exact_front, cm=cm, cm_front=cm_front & cm_ok))
    return p, runs


def _cat(runs, key):
    return np.concatenate([np.asarray(r[key]) for r in runs])


def _item(runs, name):
    return np.concatenate([np.asarray(getattr(r["rep"], name), dtype=float) for r in runs])


def test_two_view_instances_are_many_and_varied(two_view_runs):
    _, runs = two_view_runs
    assert sum(r["x"][0].shape[1] for r in runs) >= 1000
    assert max(r["sigma"] for r in runs) > 8.0
    # The mix includes instances whose unconstrained optimum is not in front (distant points).
    assert 0 < np.sum(~_cat(runs, "exact_front")) < 0.2 * _cat(runs, "exact_front").size



def _two_view_certified_and_honest(two_view_runs, kinds):
    p, runs = two_view_runs
    for r in runs:
        if r["kind"] not in kinds:
            continue
        P, x = list(r["P"]), list(r["x"])
        status = np.asarray(r["rep"].itemStatus)
        assert np.all(status == g.STATUS_OPTIMAL), (r["kind"], np.flatnonzero(status != g.STATUS_OPTIMAL),
                                                    [r["rep"].itemMessage[j] for j in
                                                     np.flatnonzero(status != g.STATUS_OPTIMAL)[:3]])
        recomputed = _check_report_invariants(P, x, r["X3"], r["rep"], p, "L2_L2")
        # Where the N-view form gives no finite point (a point at infinity), the two-view form's
        # homogeneous point must carry the reported cost.
        cost = np.asarray(r["rep"].itemCost)
        inf_pts = ~np.isfinite(recomputed)
        if inf_pts.any():
            c4 = G.cost(P, [xx[:, inf_pts] for xx in x], r["X4"][:, inf_pts], "L2_L2")
            assert np.allclose(c4, cost[inf_pts], rtol=1e-6, atol=1e-9), r["kind"]


def test_two_view_every_instance_is_certified_and_honest(two_view_runs):
    _two_view_certified_and_honest(two_view_runs, [k for k in TWO_VIEW_KINDS if k != "distant"])


def test_two_view_distant_points_are_certified_and_honest(two_view_runs):
    _two_view_certified_and_honest(two_view_runs, ["distant"])


def test_two_view_never_above_correct_matches(two_view_runs):
    """DESIGN.md §9: never above cv2.correctMatches' cost (beyond the certificate's tolerance)
    wherever its point is in front of both cameras."""
    p, runs = two_view_runs
    ours, cm, front = _item(runs, "itemCost"), _cat(runs, "cm"), _cat(runs, "cm_front")
    tol = np.maximum(p.absTol, p.relTol * np.where(np.isfinite(ours), ours, 0.0))
    excess = ours - cm
    bad = front & (~np.isfinite(ours) | (excess > tol + FLOAT * cm))
    assert not bad.any(), (np.flatnonzero(bad), ours[bad], cm[bad])
    above = np.sum(front & (ours > cm * (1 + 1e-6)))
    below = np.sum(front & (ours < cm * (1 - 1e-6)))
    print("\ntwo views: %d instances, %d with correctMatches' point in front; ours above it by > 1e-6 "
          "relative: %d (max %.2e), below: %d" % (ours.size, front.sum(), above,
                                                  np.max(np.where(front, excess / np.maximum(cm, 1e-12), -np.inf)),
                                                  below))
    # The certificate allows relTol above the optimum, but with polishing the returned point is
    # essentially the optimum: being above correctMatches must be rare.
    assert above <= 0.01 * front.sum()


def test_two_view_exact_search_confirms_and_bounds(two_view_runs):
    """The exact two-view optimum (unconstrained) is a lower bound on any honest cost, so ours is
    never below it; where it is in front of both cameras it is the constrained optimum too, so the
    certified LB is ≤ it and ours ≤ it + tolerance. Where ours beats correctMatches, this is what
    confirms it."""
    p, runs = two_view_runs
    ours, lb = _item(runs, "itemCost"), _item(runs, "itemLowerBound")
    exact, front = _cat(runs, "exact"), _cat(runs, "exact_front")
    cm = _cat(runs, "cm")
    below_cm = np.isfinite(cm) & (ours < cm * (1 - 1e-6))
    assert np.all(exact[below_cm] <= ours[below_cm] * (1 + 1e-6)), np.flatnonzero(below_cm)
    low = ours < exact * (1 - 1e-7) - 1e-12
    assert not low.any(), (np.flatnonzero(low), ours[low], exact[low])
    lb_bad = front & (lb > exact * (1 + FLOAT) + 1e-12)
    assert not lb_bad.any(), (np.flatnonzero(lb_bad), lb[lb_bad], exact[lb_bad])
    tol = np.maximum(p.absTol, p.relTol * np.where(np.isfinite(ours), ours, 0.0))
    up_bad = front & (~np.isfinite(ours) | (ours > exact + tol + FLOAT * exact))
    assert not up_bad.any(), (np.flatnonzero(up_bad), ours[up_bad], exact[up_bad])
    print("\ntwo views: ours above the exact optimum by > 1e-6 relative at %d of %d in-front instances"
          % (np.sum(front & (ours > exact * (1 + 1e-6))), front.sum()))


# --- the paper's §2 three-view example -------------------------------------------------------

PAPER_PERTURB = (0.2, -0.1, 0.0)  # breaks the three-fold symmetry: the minima differ by > 8 %


def test_paper_three_view_example_has_three_local_minima():
    """The oracle side of the example, so that the next test means something: from each vertex of
    the triangle, least squares stops at a different local minimum, all in front of all cameras,
    none at a vertex, and the global one is > 5 % better than the others."""
    Ps, xs, V = scenes.paper_three_view(PAPER_PERTURB)
    obs = [x[:, 0] for x in xs]
    assert G.in_front(Ps, xs, V).all()
    ends = [L.unconstrained_least_squares(Ps, obs, V[:, i]) for i in range(3)]
    for Xl, _ in ends:
        assert G.in_front(Ps, xs, Xl[:, None])[0]
    pts = np.array([e[0] for e in ends])
    assert np.min(np.linalg.norm(pts[:, None] - pts[None], axis=2) + 10 * np.eye(3)) > 1.0
    assert np.min(np.linalg.norm(pts - V.T, axis=1)) > 0.01
    costs = sorted(e[1] for e in ends)
    assert costs[1] > 1.05 * costs[0]


@pytest.mark.parametrize("focal", [1.0, 500.0])
def test_paper_three_view_example_global_minimum(focal):
    Ps, xs, V = scenes.paper_three_view(PAPER_PERTURB, focal=focal)
    obs = [x[:, 0] for x in xs]
    ends = [L.unconstrained_least_squares(Ps, obs, V[:, i]) for i in range(3)]
    best_local = min(c for _, c in ends)
    wrong = [c for _, c in ends if c > best_local * 1.05]
    assert len(wrong) == 2  # a local method started at either wrong vertex stays there
    ms = L.multistart(Ps, obs, "L2_L2", n_starts=80)
    assert ms.cost == pytest.approx(best_local, rel=1e-9)
    p = _params("L2_L2")
    X3, rep = _solve(xs, Ps, p)
    assert rep.itemStatus[0] == g.STATUS_OPTIMAL, rep.itemMessage[0]
    _check_report_invariants(Ps, xs, X3, rep, p, "L2_L2")
    ours = rep.itemCost[0]
    assert ours <= ms.cost + _tol(p, ours)
    assert ours < min(wrong) - _tol(p, ours)  # not one of the wrong minima
    assert rep.itemLowerBound[0] <= ms.cost * (1 + FLOAT)
    # The returned point is the global minimum's (not a point near a wrong vertex).
    glob = ends[int(np.argmin([c for _, c in ends]))][0]
    assert np.linalg.norm(X3[:, 0] - glob) < 0.1


@pytest.mark.parametrize("norm", ["L2_L1", "L1_L1"])
def test_paper_three_view_example_robust_norms(norm):
    Ps, xs, _ = scenes.paper_three_view(PAPER_PERTURB, focal=100.0)
    ms = L.multistart(Ps, [x[:, 0] for x in xs], norm, n_starts=80)
    p = _params(norm)
    X3, rep = _solve(xs, Ps, p)
    assert rep.itemStatus[0] == g.STATUS_OPTIMAL, rep.itemMessage[0]
    _check_report_invariants(Ps, xs, X3, rep, p, norm)
    assert rep.itemCost[0] <= ms.cost + _tol(p, rep.itemCost[0])
    assert rep.itemLowerBound[0] <= ms.cost * (1 + FLOAT)


# --- 3–20 views, all three norms, against multi-start ----------------------------------------

N_VIEW_SCENES = 8
POINTS_PER_SCENE = 4  # 32 instances per norm


def _n_view_instances(name):
    rng = _rng(name)
    out = []
    for s in range(N_VIEW_SCENES):
        n_views = int(rng.integers(3, 21))
        Ps = scenes.n_view_scene(rng, n_views, 0)
        Xt = scenes.points_in_view(rng, Ps, POINTS_PER_SCENE, (2.0, 10.0), margin=300)
        sigma = rng.uniform(0.5, 10.0)
        xs = scenes.observe(rng, Ps, Xt, sigma)
        for j in range(POINTS_PER_SCENE):
            # Missing observations (every point keeps ≥ 3 views) and, sometimes, one outlier.
            n_seen = int(rng.integers(3, n_views + 1))
            unseen = rng.permutation(n_views)[n_seen:]
            for v in unseen:
                xs[v][:, j] = np.nan
            if rng.random() < 0.3:
                v = rng.choice(np.setdiff1d(np.arange(n_views), unseen))
                xs[v][:, j] += rng.choice([-1, 1], size=2) * rng.uniform(20, 50, size=2)
        out.append((Ps, xs))
    return out


def _multistart_point(Ps, xs, j, norm, n_starts=60):
    seen = [v for v in range(len(Ps)) if np.isfinite(xs[v][0, j])]
    return L.multistart([Ps[v] for v in seen], [xs[v][:, j] for v in seen], norm, n_starts=n_starts, seed=j)


@pytest.mark.parametrize("norm", list(NORMS))
def test_n_views_never_beaten_by_multistart(norm):
    p = _params(norm)
    n = worse = 0
    for Ps, xs in _n_view_instances("n_views"):
        X3, rep = _solve(xs, Ps, p)
        status = np.asarray(rep.itemStatus)
        assert np.all(status == g.STATUS_OPTIMAL), [rep.itemMessage[j] for j in np.flatnonzero(status)]
        _check_report_invariants(Ps, xs, X3, rep, p, norm)
        for j in range(xs[0].shape[1]):
            ms = _multistart_point(Ps, xs, j, norm)
            assert ms.n_starts >= 50 and np.isfinite(ms.cost)
            ours, lb = rep.itemCost[j], rep.itemLowerBound[j]
            assert ms.cost >= ours - _tol(p, ours) - FLOAT * ours, (len(Ps), j, ours, ms.cost)
            assert lb <= ms.cost * (1 + FLOAT) + 1e-12, (len(Ps), j, lb, ms.cost)
            worse += ours > ms.cost * (1 + 1e-6)
            n += 1
    assert n >= 30
    print("\n%s: %d instances, ours above the multistart best by > 1e-6 relative: %d" % (norm, n, worse))


# --- cheirality: the unconstrained optimum lies behind a camera -------------------------------

def _near_camera_instance(rng, n_views):
    """Camera 1 ~10 units behind camera 2, both looking the same way (forward motion), and the point
    only 5–30 mm in front of camera 2 (inside its image). 1 px of noise moves the least-squares
    intersection by more than that, often behind camera 2. Optionally a third camera off to the
    side. Returns (Ps, xs, true point).

    Measured with the oracles: the constrained optimum of such an instance is then not attained: it
    is the limit at camera 2's centre (the cost of camera 2's centre in the other views; camera 2's
    own residual vanishes along its ray). So this is also the "point at a camera centre" case:
    the answer must be a point in front, within tolerance of that limit, with an honest cost. Its
    cost is so sensitive there that recomputing it from the returned float64 point is only good
    to ~1e-6 relative, hence a looser cost_rtol below (still far below relTol)."""
    D, f = rng.uniform(5, 15), rng.uniform(500, 1000)
    K = scenes.intrinsics(f)
    c1 = np.zeros(3)
    c2 = np.array([rng.normal(scale=0.1), rng.normal(scale=0.1), D])
    Ps = [scenes.camera(K, scenes.look_at(c1, c2 + [0, 0, 1.0]), c1),
          scenes.camera(K, scenes.look_at(c2, c2 + [0, 0, 1.0] + rng.normal(scale=0.05, size=3)), c2)]
    delta = rng.uniform(0.005, 0.03)
    X = c2 + np.r_[rng.uniform(-0.25, 0.25, size=2) * delta, delta]
    if n_views == 3:
        c3 = np.array([rng.uniform(1, 3) * rng.choice([-1, 1]), 0.0, rng.uniform(0, D / 2)])
        Ps.append(scenes.camera(K, scenes.look_at(c3, X), c3))
    return Ps, scenes.observe(rng, Ps, X[:, None], 1.0), X


@functools.lru_cache(maxsize=None)
def _near_camera_instances(name, count, n_views):
    """Rejection sampling with the oracles only: keep instances whose unconstrained least-squares
    optimum is behind camera 2 and whose constrained optimum (multi-start) is ≥ 5 % more costly."""
    rng = _rng(name)
    out = []
    while len(out) < count:
        Ps, xs, X = _near_camera_instance(rng, n_views)
        obs = [x[:, 0] for x in xs]
        Xu, cu = L.unconstrained_least_squares(Ps, obs, X)
        if n_views == 2:  # the exact unconstrained optimum, not just a local one
            F = G.fundamental_from_cameras(Ps[0], Ps[1])
            e1, e2, ce = two_view.optimal_corrections(F, xs[0], xs[1])
            Xe, front = two_view.corrected_point_in_front(Ps[0], Ps[1], e1, e2)
            if front[0] or G.depth_sign(Ps[1], Xe)[0] >= 0:
                continue
            cu = min(cu, ce[0])
        elif G.depth_sign(Ps[1], Xu[:, None])[0] >= 0:
            continue
        ms = L.multistart(Ps, obs, "L2_L2")
        if ms.cost > 1.05 * cu:
            out.append((Ps, xs, X, cu))
    return out


@pytest.mark.parametrize("norm,n_views", [("L2_L2", 2), ("L2_L2", 3), ("L2_L1", 2), ("L1_L1", 3)])
def test_cheirality_point_just_in_front_of_a_camera(norm, n_views):
    p = _params(norm)
    for Ps, xs, X, cu in _near_camera_instances("cheirality_near_%d" % n_views, 4, n_views):
        obs = [x[:, 0] for x in xs]
        ms = L.multistart(Ps, obs, norm)
        X3, rep = _solve(xs, Ps, p)
        assert rep.itemStatus[0] == g.STATUS_OPTIMAL, rep.itemMessage[0]
        assert np.all(np.isfinite(X3))
        # includes: in front of every camera
        _check_report_invariants(Ps, xs, X3, rep, p, norm, cost_rtol=1e-4)
        ours = rep.itemCost[0]
        assert ours <= ms.cost + _tol(p, ours) + FLOAT * ms.cost, (ours, ms.cost)
        assert rep.itemLowerBound[0] <= ms.cost * (1 + FLOAT) + 1e-12
        if norm == "L2_L2":
            # An honest constrained cost is above the unconstrained optimum, here by ≥ 5 % (it was
            # selected so): a method ignoring cheirality would return the cheaper point behind.
            assert ours >= cu * 1.04, (ours, cu)
        if n_views == 2:
            X4 = np.asarray(g.triangulatePoints(Ps[0], Ps[1], xs[0], xs[1]), dtype=np.float64)
            assert np.all(G.depth_sign(Ps[0], X4) > 0) and np.all(G.depth_sign(Ps[1], X4) > 0)


def test_cheirality_diverging_rays_two_views():
    """Distant points over a short baseline with noise: where the rays diverge, the exact two-view
    optimum is behind both cameras and the constrained optimum is at (or near) infinity. The two-view
    form must return a point in front of both cameras (in the limit, at infinity: both depths of the
    same sign) carrying the reported cost."""
    rng = _rng("cheirality_diverging")
    p = _params("L2_L2")
    found = 0
    while found < 8:
        P1, P2, depth, _ = scenes.two_view_pair(rng, "distant")
        Xt = scenes.points_in_view(rng, [P1, P2], 20, (depth[1], 3 * depth[1]))
        x1, x2 = scenes.observe(rng, [P1, P2], Xt, 2.0)
        F = G.fundamental_from_cameras(P1, P2)
        e1, e2, exact = two_view.optimal_corrections(F, x1, x2)
        Xe, _ = two_view.corrected_point_in_front(P1, P2, e1, e2)
        behind = (G.depth_sign(P1, Xe) < 0) & (G.depth_sign(P2, Xe) < 0)
        if not behind.any():
            continue
        sel = np.flatnonzero(behind)
        found += sel.size
        y1, y2 = x1[:, sel], x2[:, sel]
        X3, rep = _solve([y1, y2], [P1, P2], p)
        assert np.all(np.asarray(rep.itemStatus) == g.STATUS_OPTIMAL), list(rep.itemMessage)
        _check_report_invariants([P1, P2], [y1, y2], X3, rep, p, "L2_L2")
        X4 = np.asarray(g.triangulatePoints(P1, P2, y1, y2), dtype=np.float64)
        X4 = X4 / np.linalg.norm(X4, axis=0)
        for j in range(sel.size):
            ms = L.multistart([P1, P2], [y1[:, j], y2[:, j]], "L2_L2")
            ours = rep.itemCost[j]
            assert ours <= ms.cost + _tol(p, ours) + FLOAT * ms.cost
            assert rep.itemLowerBound[j] <= ms.cost * (1 + FLOAT) + 1e-12
            assert ours >= exact[sel[j]] * (1 - 1e-7)
            d = np.array([P1[2] @ X4[:, j], P2[2] @ X4[:, j]])
            if abs(X4[3, j]) > 1e-9:
                assert np.all(d * X4[3, j] > 0), (j, X4[:, j])
            else:
                assert d[0] * d[1] > 0, (j, X4[:, j])
            c4 = G.cost([P1, P2], [y1[:, [j]], y2[:, [j]]], X4[:, [j]], "L2_L2")[0]
            assert c4 == pytest.approx(ours, rel=1e-6, abs=1e-9)


def _facing_away_instances(feasible, count):
    """One camera's matrix negated (the sign convention of P gone wrong): it projects as before but
    its 'front' is the other side, so the point the data describe is behind it. Instances where some
    point (X₄ ≥ 0) is in front of every camera (an LP decides), or where none is."""
    rng = _rng("cheirality_facing_away")
    out = []
    while len(out) < count:
        n_views = int(rng.integers(3, 7))
        Ps = scenes.n_view_scene(rng, n_views, 0, spread=0.6)
        Xt = scenes.points_in_view(rng, Ps, 1, (2.0, 10.0))
        xs = scenes.observe(rng, Ps, Xt, 1.0)
        k = int(rng.integers(n_views))
        Ps[k] = -Ps[k]
        if G.cheirality_feasible(Ps)[1] == feasible:
            out.append((Ps, xs))
    return out


def test_cheirality_camera_facing_away_no_point_in_front():
    """Where no point is in front of every camera the only honest answer is STATUS_INFEASIBLE
    (certified: the message says so) and NaN."""
    p = _params("L2_L2")
    for Ps, xs in _facing_away_instances(False, 3):
        X3, rep = _solve(xs, Ps, p)
        assert rep.itemStatus[0] == g.STATUS_INFEASIBLE, (rep.itemStatus[0], rep.itemMessage[0])
        assert "certified" in rep.itemMessage[0]
        assert np.all(np.isnan(X3))


def test_cheirality_camera_facing_away():
    """Where some point is in front of every camera, the result must be in front of all, certified,
    and no worse than multi-start. The optimum is then often the limit at the facing-away camera's
    centre (a 0/0 of its term) and costs are ~1e7 px²."""
    p = _params("L2_L2")
    for Ps, xs in _facing_away_instances(True, 4):
        X3, rep = _solve(xs, Ps, p)
        ms = L.multistart(Ps, [x[:, 0] for x in xs], "L2_L2")
        assert np.isfinite(ms.cost)
        assert rep.itemStatus[0] == g.STATUS_OPTIMAL, rep.itemMessage[0]
        _check_report_invariants(Ps, xs, X3, rep, p, "L2_L2")
        ours = rep.itemCost[0]
        assert ours <= ms.cost + _tol(p, ours) + FLOAT * ms.cost, (ours, ms.cost)
        assert rep.itemLowerBound[0] <= ms.cost * (1 + FLOAT) + 1e-12


# --- the paper's §6.1 synthetic setups --------------------------------------------------------

@pytest.mark.parametrize("norm", list(NORMS))
def test_forward_motion_cameras_at_5_6_7(norm):
    rng = _rng("forward_motion_" + norm)
    p = _params(norm)
    for sigma in (0.5, 1.0, 2.0, 5.0, 1.0, 5.0):
        Ps, xs, Xt = scenes.forward_motion(rng, sigma)
        X3, rep = _solve(xs, Ps, p)
        assert rep.itemStatus[0] == g.STATUS_OPTIMAL, rep.itemMessage[0]
        _check_report_invariants(Ps, xs, X3, rep, p, norm)
        ms = L.multistart(Ps, [x[:, 0] for x in xs], norm, n_starts=60)
        ours = rep.itemCost[0]
        assert ours <= ms.cost + _tol(p, ours) + FLOAT * ms.cost, (sigma, ours, ms.cost)
        assert rep.itemLowerBound[0] <= ms.cost * (1 + FLOAT) + 1e-12


@pytest.mark.parametrize("scale", [1.0, 100.0])  # the paper's σ = 0.01, outlier 0.1 px; and ×100
@pytest.mark.parametrize("norm", list(NORMS))
def test_circle_with_one_outlier(norm, scale):
    rng = _rng("circle_%s_%g" % (norm, scale))
    p = _params(norm)
    for n_views in (2, 3, 5, 9):
        Ps, xs, Xt = scenes.circle_with_outlier(rng, n_views, sigma=0.01 * scale, outlier=0.1 * scale)
        X3, rep = _solve(xs, Ps, p)
        assert rep.itemStatus[0] == g.STATUS_OPTIMAL, rep.itemMessage[0]
        _check_report_invariants(Ps, xs, X3, rep, p, norm)
        ms = L.multistart(Ps, [x[:, 0] for x in xs], norm, n_starts=60)
        ours = rep.itemCost[0]
        assert ours <= ms.cost + _tol(p, ours) + FLOAT * ms.cost, (n_views, ours, ms.cost)
        assert rep.itemLowerBound[0] <= ms.cost * (1 + FLOAT) + 1e-12
        # The estimate is near the true point (the outlier is small against the geometry).
        assert np.linalg.norm(X3[:, 0] - Xt[:, 0]) < 0.05 * scale ** 0.5 + 0.02


def test_forward_motion_optimum_at_infinity_is_reported():
    """Three cameras on one axis (samples/paper_experiments.py, Figure 4, σ = 4 px): every direction
    v = (a, b, 1, 0) projects to the same point (f·a, f·b) in all three, so the best direction costs
    Σ‖x_k − mean‖², and here no finite point does better. The point is NaN (no Euclidean point), the
    report says why and certifies that cost; a local search over finite points started from many
    places (scipy least squares) never gets below the certified bound."""
    from scipy.optimize import least_squares

    Ps = [np.array([[500.0, 0, 0, 0], [0, 500.0, 0, 0], [0, 0, 1, d]]) for d in (5.0, 6.0, 7.0)]
    x = np.array([[-18.79219773031521, -7.928213769509683], [-26.75790328395974, -7.781204485055923],
                  [-22.952662054618504, -0.19089580570808717]])
    X, rep = g.triangulatePoints([xk.reshape(2, 1) for xk in x], Ps, g.Params(numThreads=1))
    assert rep.itemStatus[0] == g.STATUS_OPTIMAL, rep.itemMessage[0]
    assert np.all(np.isnan(X[:, 0])) and "infinity" in rep.itemMessage[0]
    direction_cost = float(np.sum((x - x.mean(axis=0)) ** 2))
    assert rep.itemCost[0] == pytest.approx(direction_cost, rel=1e-6)

    def res(p):
        Xh = np.r_[p, 1.0]
        out = []
        for P, xk in zip(Ps, x):
            q = P @ Xh
            out.extend(q[:2] / q[2] - xk)
        return np.array(out)

    rng = np.random.default_rng(4)
    for _ in range(30):
        p0 = np.r_[rng.uniform(-1, 1, 2), rng.uniform(-3, 50)]
        p = least_squares(res, p0, method="lm", max_nfev=2000).x
        if all((P @ np.r_[p, 1.0])[2] > 0 for P in Ps):
            assert float(np.sum(res(p) ** 2)) >= rep.itemLowerBound[0] * (1 - 1e-9)
