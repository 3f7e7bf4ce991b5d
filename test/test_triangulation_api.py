"""The triangulation API: the cv2 two-view signature, the N-view batch form, its Report, the
progress callback, and every bad input of issue 3 ("Bad input": a clear exception naming the
argument for malformed arrays; in a batch a per-point STATUS_INVALID_INPUT, or an honest status,
with the rest of the batch solved; never a crash, a hang or a silent wrong point)."""

import threading
import time
import zlib

import cv2
import numpy as np
import pytest

import globalopt as g
from oracles import geometry as G
from oracles import scenes

HONEST = (g.STATUS_OPTIMAL, g.STATUS_ITERATION_LIMIT, g.STATUS_TIME_LIMIT, g.STATUS_INFEASIBLE,
          g.STATUS_NUMERICAL_ERROR, g.STATUS_INVALID_INPUT)


def _rng(name):
    return np.random.default_rng(zlib.crc32(name.encode()))


def _params(**kw):
    kw.setdefault("timeLimit", 30.0)
    return g.Params(**kw)


def _scene(name, n_views=3, n_points=20, sigma=0.5):
    rng = _rng(name)
    Ps = scenes.n_view_scene(rng, n_views, 0, spread=0.8)
    X = scenes.points_in_view(rng, Ps, n_points, (3.0, 8.0))
    return Ps, scenes.observe(rng, Ps, X, sigma), X


def _pair(name, n=12, sigma=0.0):
    rng = _rng(name)
    P1, P2, depth, _ = scenes.two_view_pair(rng, "normal")
    X = scenes.points_in_view(rng, [P1, P2], n, depth)
    x1, x2 = scenes.observe(rng, [P1, P2], X, sigma)
    return P1, P2, x1, x2, X


def _assert_solved(Ps, xs, X3, rep, cols, norm="L2_L2"):
    """Columns cols are certified, in front, with honest costs."""
    cols = np.asarray(cols)
    status = np.asarray(rep.itemStatus)
    assert np.all(status[cols] == g.STATUS_OPTIMAL), [rep.itemMessage[j] for j in cols]
    sub = [x[:, cols] for x in xs]
    assert np.all(np.isfinite(X3[:, cols]))
    assert G.in_front(Ps, sub, X3[:, cols]).all()
    c = G.cost(Ps, sub, X3[:, cols], norm)
    assert np.allclose(c, np.asarray(rep.itemCost)[cols], rtol=1e-6, atol=1e-9)


def _assert_honest(Ps, xs, X3, rep, j, norm="L2_L2"):
    """Whatever the status of point j: if OPTIMAL its cost is verifiable from the returned point
    and the point is in front; if INVALID_INPUT or INFEASIBLE the point is NaN; the bound never
    exceeds the cost."""
    s = rep.itemStatus[j]
    assert s in HONEST
    assert isinstance(rep.itemMessage[j], str)
    if s in (g.STATUS_INVALID_INPUT, g.STATUS_INFEASIBLE):
        assert np.all(np.isnan(X3[:, j])), X3[:, j]
        assert rep.itemMessage[j], "an invalid or infeasible point needs a reason in itemMessage"
        return
    assert rep.itemLowerBound[j] <= rep.itemCost[j] * (1 + 1e-9) + 1e-12
    if s == g.STATUS_OPTIMAL:
        assert rep.itemCost[j] - rep.itemLowerBound[j] <= max(1e-9, 0.01 * rep.itemCost[j]) * (1 + 1e-6)
        if np.all(np.isfinite(X3[:, j])):
            seen = [v for v in range(len(Ps)) if np.isfinite(xs[v][0, j])]
            sub_P = [Ps[v] for v in seen]
            sub_x = [xs[v][:, [j]] for v in seen]
            assert G.in_front(sub_P, sub_x, X3[:, [j]])[0]
            c = G.cost(sub_P, sub_x, X3[:, [j]], norm)[0]
            assert c == pytest.approx(rep.itemCost[j], rel=1e-6, abs=1e-9)


# --- the cv2 two-view signature ------------------------------------------------------------

def _same_points_up_to_scale(A, B, tol):
    A = G.normalise_point_columns(A)
    B = G.normalise_point_columns(B)
    s = np.sign(np.sum(A * B, axis=0))
    return np.max(np.abs(A - B * s)) < tol


@pytest.mark.parametrize("layout", ["2xN", "Nx2", "Nx1x2"])
@pytest.mark.parametrize("pdtype", [np.float32, np.float64])
@pytest.mark.parametrize("xdtype", [np.float32, np.float64])
def test_two_view_signature_matches_cv2(layout, pdtype, xdtype):
    P1, P2, x1, x2, X = _pair("two_view_signature")
    def shape(x):
        x = x.astype(xdtype)
        return {"2xN": x, "Nx2": np.ascontiguousarray(x.T), "Nx1x2": np.ascontiguousarray(x.T.reshape(-1, 1, 2))}[layout]
    P1c, P2c = P1.astype(pdtype), P2.astype(pdtype)
    ours = g.triangulatePoints(P1c, P2c, shape(x1), shape(x2))
    # cv2 reads 2×N (and N×1×2) only; its result on the 2×N layout of the same data is the reference.
    ref = cv2.triangulatePoints(P1c, P2c, x1.astype(xdtype), x2.astype(xdtype))
    assert isinstance(ours, np.ndarray)
    assert ours.shape == (4, x1.shape[1]) == ref.shape
    assert ours.dtype == ref.dtype, "cv2 gives %s for P %s, points %s" % (ref.dtype, pdtype, xdtype)
    tol = 1e-3 if np.float32 in (pdtype, xdtype) else 1e-7
    assert _same_points_up_to_scale(ours.astype(np.float64), ref.astype(np.float64), tol)
    # Noiseless: the true points, in front of both cameras.
    assert _same_points_up_to_scale(ours.astype(np.float64), G.homogeneous(X), tol)
    assert np.all(G.depth_sign(P1, ours.astype(np.float64)) > 0)
    assert np.all(G.depth_sign(P2, ours.astype(np.float64)) > 0)


def test_two_view_cv2_shape_of_n1x2_matches_cv2():
    P1, P2, x1, x2, _ = _pair("two_view_n1x2", n=7)
    a = np.ascontiguousarray(x1.T.reshape(-1, 1, 2))
    b = np.ascontiguousarray(x2.T.reshape(-1, 1, 2))
    ref = cv2.triangulatePoints(P1, P2, a, b)
    ours = g.triangulatePoints(P1, P2, a, b)
    assert ours.shape == ref.shape == (4, 7)
    assert _same_points_up_to_scale(ours, ref, 1e-7)


def test_two_view_two_points_is_read_as_2xN():
    """N = 2 is ambiguous (2×2): like cv2, rows are coordinates."""
    P1, P2, x1, x2, X = _pair("two_view_2x2", n=2)
    ours = g.triangulatePoints(P1, P2, x1, x2)
    assert _same_points_up_to_scale(ours, G.homogeneous(X), 1e-7)


def test_two_view_noisy_is_the_optimum_and_agrees_with_the_batch_form():
    P1, P2, x1, x2, X = _pair("two_view_noisy", n=30, sigma=2.0)
    X4 = g.triangulatePoints(P1, P2, x1, x2)
    X3, rep = g.triangulatePoints([x1, x2], [P1, P2], _params())
    assert np.all(np.asarray(rep.itemStatus) == g.STATUS_OPTIMAL)
    assert _same_points_up_to_scale(X4, G.homogeneous(X3), 1e-6)
    # Better (or equal) than linear triangulation, by the reprojection error.
    lin = cv2.triangulatePoints(P1, P2, x1, x2)
    assert np.all(G.cost([P1, P2], [x1, x2], X4) <= G.cost([P1, P2], [x1, x2], lin) * (1 + 1e-9) + 1e-12)


def test_two_view_coincident_centres_give_zero_columns():
    """The header's contract: a point that cannot be triangulated is (0, 0, 0, 0)."""
    rng = _rng("two_view_coincident")
    c = np.array([0.0, 0.0, -5.0])
    P1 = scenes.random_camera(rng, c, np.zeros(3))
    P2 = scenes.random_camera(rng, c, np.array([0.3, 0.0, 0.0]))
    X = scenes.points_in_view(rng, [P1, P2], 5, (3.0, 6.0))
    x1, x2 = scenes.observe(rng, [P1, P2], X, 0.5)
    X4 = g.triangulatePoints(P1, P2, x1, x2)
    assert X4.shape == (4, 5)
    assert np.all(X4 == 0)


# --- the N-view batch form -------------------------------------------------------------------

def test_batch_report_fields_and_totals():
    Ps, xs, X = _scene("batch_report", n_views=4, n_points=15)
    X3, rep = g.triangulatePoints(xs, Ps, _params())
    assert isinstance(X3, np.ndarray) and X3.shape == (3, 15) and X3.dtype == np.float64
    M = 15
    for name in ("itemStatus", "itemCost", "itemLowerBound", "itemGap", "itemTime", "itemIterations",
                 "itemNodes", "itemSocpSolves", "itemSocpIterations"):
        a = np.asarray(getattr(rep, name))
        assert a.shape == (M,), name
        assert np.all(np.isfinite(a)), name
    assert len(rep.itemMessage) == M and all(isinstance(m, str) for m in rep.itemMessage)
    _assert_solved(Ps, xs, X3, rep, np.arange(M))
    cost, lb = np.asarray(rep.itemCost), np.asarray(rep.itemLowerBound)
    assert rep.status == g.STATUS_OPTIMAL
    assert rep.cost == pytest.approx(cost.sum(), rel=1e-9)
    assert rep.lowerBound == pytest.approx(lb.sum(), rel=1e-9)
    assert rep.lowerBound <= rep.cost
    assert np.allclose(np.asarray(rep.itemGap), cost - lb, rtol=1e-9, atol=1e-12)
    assert np.all(np.asarray(rep.itemNodes) >= 1) and np.all(np.asarray(rep.itemSocpSolves) >= 1)
    assert rep.nodes == np.sum(rep.itemNodes) and rep.socpSolves == np.sum(rep.itemSocpSolves)
    assert rep.iterations == np.sum(rep.itemIterations)
    assert rep.socpIterations == np.sum(rep.itemSocpIterations)
    assert rep.timeTotal > 0 and np.all(np.asarray(rep.itemTime) >= 0)
    line = rep.brief()
    assert isinstance(line, str) and line.startswith("OPTIMAL")
    # Close to the true points (σ = 0.5 px).
    assert np.max(np.linalg.norm(X3 - X, axis=0)) < 0.1


def test_batch_layouts_and_dtypes_agree():
    Ps, xs, _ = _scene("batch_layouts", n_views=3, n_points=9)
    ref, rep = g.triangulatePoints(xs, Ps, _params())
    for conv in (lambda x: np.ascontiguousarray(x.T),  # M×2
                 lambda x: x.astype(np.float32)):
        X3, rep2 = g.triangulatePoints([conv(x) for x in xs], Ps, _params())
        assert X3.shape == (3, 9)
        tol = 1e-3 if conv(xs[0]).dtype == np.float32 else 1e-9
        assert np.allclose(X3, ref, atol=tol * 10, rtol=tol)
    X3, _ = g.triangulatePoints(xs, [P.astype(np.float32) for P in Ps], _params())
    assert np.allclose(X3, ref, atol=1e-2)


def test_batch_missing_observations_and_threads_are_deterministic():
    Ps, xs, X = _scene("batch_missing", n_views=6, n_points=40, sigma=1.0)
    rng = _rng("batch_missing_mask")
    for j in range(40):
        for v in rng.permutation(6)[: rng.integers(0, 5)]:  # keeps ≥ 2 views
            xs[v][:, j] = np.nan
    X1, r1 = g.triangulatePoints(xs, Ps, _params(numThreads=1))
    X2, r2 = g.triangulatePoints(xs, Ps, _params(numThreads=2))
    _assert_solved(Ps, xs, X1, r1, np.arange(40))
    assert np.array_equal(np.asarray(r1.itemStatus), np.asarray(r2.itemStatus))
    assert np.allclose(X1, X2, rtol=1e-9, atol=1e-9)
    assert np.allclose(r1.itemCost, r2.itemCost, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("norm", [g.NORM_L2_L1, g.NORM_L1_L1])
def test_batch_robust_norms_costs_are_in_the_callers_pixels(norm):
    Ps, xs, _ = _scene("batch_norms", n_views=4, n_points=10, sigma=1.0)
    X3, rep = g.triangulatePoints(xs, Ps, _params(norm=norm))
    _assert_solved(Ps, xs, X3, rep, np.arange(10), {g.NORM_L2_L1: "L2_L1", g.NORM_L1_L1: "L1_L1"}[norm])


def test_empty_batch():
    Ps, xs, _ = _scene("batch_empty", n_points=3)
    X3, rep = g.triangulatePoints([x[:, :0] for x in xs], Ps, _params())
    assert X3.shape == (3, 0) and len(rep.itemStatus) == 0


# --- bad arrays raise globalopt.error naming the argument ----------------------------------

def _raises_naming(fn, *names):
    with pytest.raises(g.error) as info:
        fn()
    msg = str(info.value)
    assert any(n in msg for n in names), msg
    assert isinstance(info.value, ValueError)


BAD_P = {
    "3x3": np.eye(3),
    "4x4": np.eye(4),
    "4x3": np.ones((4, 3)),
    "flat12": np.arange(12.0),
    "empty": np.zeros((0, 4)),
}


@pytest.mark.parametrize("which", ["1", "2"])
@pytest.mark.parametrize("bad", list(BAD_P))
def test_two_view_bad_projection_matrix(which, bad):
    P1, P2, x1, x2, _ = _pair("bad_p")
    args = [P1, P2, x1, x2]
    args[int(which) - 1] = BAD_P[bad]
    _raises_naming(lambda: g.triangulatePoints(*args), "projMatr" + which)


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_two_view_non_finite_projection_matrix(value):
    P1, P2, x1, x2, _ = _pair("bad_p_nan")
    P2 = P2.copy()
    P2[1, 2] = value
    _raises_naming(lambda: g.triangulatePoints(P1, P2, x1, x2), "projMatr2")


def test_two_view_points_of_different_lengths():
    P1, P2, x1, x2, _ = _pair("bad_len")
    _raises_naming(lambda: g.triangulatePoints(P1, P2, x1, x2[:, :-1]), "projPoints")


@pytest.mark.parametrize("bad", ["3xN", "Nx3", "1d", "Nx2x1x1", "Nx1x3"])
def test_two_view_points_of_wrong_shape(bad):
    P1, P2, x1, x2, _ = _pair("bad_shape", n=7)
    y = {"3xN": np.vstack([x2, np.ones((1, 7))]), "Nx3": np.vstack([x2, np.ones((1, 7))]).T.copy(),
         "1d": x2.ravel(), "Nx2x1x1": x2.T.reshape(7, 2, 1, 1).copy(),
         "Nx1x3": np.vstack([x2, np.ones((1, 7))]).T.reshape(7, 1, 3).copy()}[bad]
    _raises_naming(lambda: g.triangulatePoints(P1, P2, x1, y), "projPoints2")


def test_two_view_points_of_wrong_dtype_or_kind():
    P1, P2, x1, x2, _ = _pair("bad_dtype", n=5)
    for bad in (x2.astype(np.complex128), "not an array", None):
        with pytest.raises((g.error, TypeError)) as info:
            g.triangulatePoints(P1, P2, x1, bad)
        if isinstance(info.value, g.error):
            assert "projPoints2" in str(info.value)


@pytest.mark.parametrize("bad", list(BAD_P))
def test_batch_bad_projection_matrix(bad):
    Ps, xs, _ = _scene("batch_bad_p")
    Ps = list(Ps)
    Ps[1] = BAD_P[bad]
    _raises_naming(lambda: g.triangulatePoints(xs, Ps, _params()), "projectionMatrices")


@pytest.mark.parametrize("value", [np.nan, np.inf])
def test_batch_non_finite_projection_matrix(value):
    Ps, xs, _ = _scene("batch_bad_p_nan")
    Ps = [P.copy() for P in Ps]
    Ps[2][0, 0] = value
    _raises_naming(lambda: g.triangulatePoints(xs, Ps, _params()), "projectionMatrices")


def test_batch_views_of_different_lengths_or_counts():
    Ps, xs, _ = _scene("batch_bad_len")
    ys = list(xs)
    ys[1] = ys[1][:, :-1]
    _raises_naming(lambda: g.triangulatePoints(ys, Ps, _params()), "points2d")
    _raises_naming(lambda: g.triangulatePoints(xs[:2], Ps, _params()), "points2d", "projectionMatrices")
    _raises_naming(lambda: g.triangulatePoints(xs, Ps[:2], _params()), "points2d", "projectionMatrices")


@pytest.mark.parametrize("bad", ["3xM", "1d", "3d"])
def test_batch_points_of_wrong_shape(bad):
    Ps, xs, _ = _scene("batch_bad_shape", n_points=5)
    ys = list(xs)
    ys[0] = {"3xM": np.vstack([xs[0], np.ones((1, 5))]), "1d": xs[0].ravel(),
             "3d": xs[0].reshape(2, 5, 1).repeat(2, axis=2)}[bad]
    _raises_naming(lambda: g.triangulatePoints(ys, Ps, _params()), "points2d")


def test_batch_no_views():
    _raises_naming(lambda: g.triangulatePoints([], [], _params()), "points2d", "projectionMatrices")


# --- per-point problems: STATUS_INVALID_INPUT (or an honest status), the rest solved ----------

def test_fewer_than_two_observations():
    Ps, xs, _ = _scene("few_obs", n_views=3, n_points=6)
    xs = [x.copy() for x in xs]
    for v in (0, 1):
        xs[v][:, 2] = np.nan  # point 2: one view
    for v in range(3):
        xs[v][:, 4] = np.nan  # point 4: no view
    X3, rep = g.triangulatePoints(xs, Ps, _params(numThreads=2))
    for j in (2, 4):
        assert rep.itemStatus[j] == g.STATUS_INVALID_INPUT
        assert np.all(np.isnan(X3[:, j])) and rep.itemMessage[j]
    _assert_solved(Ps, xs, X3, rep, [0, 1, 3, 5])
    assert rep.status != g.STATUS_OPTIMAL


def test_non_finite_observation():
    """Both coordinates NaN means unseen; Inf, or NaN in one coordinate only, is invalid."""
    Ps, xs, _ = _scene("bad_obs", n_views=3, n_points=6)
    xs = [x.copy() for x in xs]
    xs[0][0, 1] = np.inf
    xs[1][1, 3] = np.nan  # only v
    X3, rep = g.triangulatePoints(xs, Ps, _params())
    for j in (1, 3):
        assert rep.itemStatus[j] == g.STATUS_INVALID_INPUT, (j, rep.itemMessage[j])
        assert np.all(np.isnan(X3[:, j]))
    _assert_solved(Ps, xs, X3, rep, [0, 2, 4, 5])


def test_coincident_camera_centres():
    """All cameras of a point share one centre: depth is unobservable (header: INVALID_INPUT).
    Other points, seen by a third camera as well, are solved."""
    rng = _rng("coincident")
    c = np.array([0.0, 0.0, -6.0])
    Pa = scenes.random_camera(rng, c, np.zeros(3))
    Pb = scenes.random_camera(rng, c, np.array([0.2, 0.1, 0.0]))
    Pc = scenes.random_camera(rng, np.array([2.0, 0.0, -5.0]), np.zeros(3))
    Ps = [Pa, Pb, Pc]
    X = scenes.points_in_view(rng, Ps, 6, (4.0, 8.0))
    xs = [x.copy() for x in scenes.observe(rng, Ps, X, 0.5)]
    xs[2][:, :3] = np.nan  # points 0..2 are seen only from the common centre
    X3, rep = g.triangulatePoints(xs, Ps, _params())
    for j in range(3):
        assert rep.itemStatus[j] == g.STATUS_INVALID_INPUT, (j, rep.itemStatus[j], rep.itemMessage[j])
        assert np.all(np.isnan(X3[:, j]))
    _assert_solved(Ps, xs, X3, rep, [3, 4, 5])


def test_identical_cameras_and_observations():
    """Two identical cameras and identical observations: coincident centres again."""
    rng = _rng("identical_cameras")
    Pa = scenes.random_camera(rng, np.array([0.0, 0.0, -6.0]), np.zeros(3))
    X = scenes.points_in_view(rng, [Pa], 6, (4.0, 8.0))
    x = scenes.observe(rng, [Pa], X, 0.5)[0]
    X3, rep = g.triangulatePoints([x, x.copy()], [Pa, Pa.copy()], _params())
    assert np.all(np.asarray(rep.itemStatus) == g.STATUS_INVALID_INPUT)
    assert np.all(np.isnan(X3))


def test_point_at_a_camera_centre():
    """The point is camera 0's centre: its image there is undefined (we give the principal point);
    the other views see the centre exactly. The infimum (0) is not attained in front of camera 0.
    Whatever the status, it must be honest; the other points are solved."""
    Ps, xs, X = _scene("at_centre", n_views=3, n_points=5)
    C0 = G.camera_centre(Ps[0])[:3]
    xs = [x.copy() for x in xs]
    for v in (1, 2):
        xs[v][:, 2] = G.project(Ps[v], C0[:, None])[:, 0]
    xs[0][:, 2] = (320.0, 240.0)
    t0 = time.time()
    X3, rep = g.triangulatePoints(xs, Ps, _params())
    assert time.time() - t0 < 30
    _assert_honest(Ps, xs, X3, rep, 2)
    _assert_solved(Ps, xs, X3, rep, [0, 1, 3, 4])


def test_all_observations_identical():
    """Every view reports the same pixel for the point: a valid (if odd) problem: honest status."""
    Ps, xs, _ = _scene("identical_obs", n_views=4, n_points=4)
    xs = [x.copy() for x in xs]
    for v in range(4):
        xs[v][:, 1] = (320.0, 240.0)
    X3, rep = g.triangulatePoints(xs, Ps, _params())
    _assert_honest(Ps, xs, X3, rep, 1)
    _assert_solved(Ps, xs, X3, rep, [0, 2, 3])


@pytest.mark.parametrize("where", ["one_view", "all_views"])
def test_huge_coordinates(where):
    """Observations at 1e6 px: an honest status (they are far outside any image, but finite)."""
    Ps, xs, _ = _scene("huge_" + where, n_views=3, n_points=4)
    xs = [x.copy() for x in xs]
    views = [1] if where == "one_view" else [0, 1, 2]
    for v in views:
        xs[v][:, 0] = (1e6, -1e6) if v != 2 else (1e6, 1e6)
    t0 = time.time()
    X3, rep = g.triangulatePoints(xs, Ps, _params())
    assert time.time() - t0 < 30
    _assert_honest(Ps, xs, X3, rep, 0)
    _assert_solved(Ps, xs, X3, rep, [1, 2, 3])


def test_huge_but_consistent_coordinates_are_solved():
    """Pixel coordinates near 1e6 that are exactly consistent (a camera with its principal point at
    1e6): nothing wrong with the data, so it must certify, with a tiny cost."""
    Ps, xs, X = _scene("huge_consistent", n_views=3, n_points=5, sigma=0.3)
    T = np.array([[1, 0, 1e6], [0, 1, 1e6], [0, 0, 1.0]])
    Ps = [T @ P for P in Ps]
    xs = [x + 1e6 for x in xs]
    X3, rep = g.triangulatePoints(xs, Ps, _params())
    _assert_solved(Ps, xs, X3, rep, np.arange(5))
    assert np.max(np.linalg.norm(X3 - X, axis=0)) < 0.1


# --- Params out of range --------------------------------------------------------------------

BAD_PARAMS = [
    ("relTol", -0.1), ("relTol", 1.0), ("relTol", np.nan), ("relTol", np.inf),
    ("absTol", -1.0), ("absTol", np.nan),
    ("maxIterations", 0), ("maxIterations", -5),
    ("timeLimit", -1.0), ("timeLimit", np.nan),
    ("maxReprojError", -1.0), ("maxReprojError", np.inf),
    ("numThreads", -1),
    ("norm", 3), ("norm", -1),
]


@pytest.mark.parametrize("name,value", BAD_PARAMS, ids=["%s=%s" % nv for nv in BAD_PARAMS])
def test_params_out_of_range_raise(name, value):
    Ps, xs, _ = _scene("bad_params", n_points=3)
    with pytest.raises(ValueError, match=name):
        p = g.Params()
        setattr(p, name, value)
        g.triangulatePoints(xs, Ps, p)


def test_params_both_tolerances_zero_raise():
    Ps, xs, _ = _scene("bad_params", n_points=3)
    with pytest.raises(ValueError, match="Tol"):
        g.triangulatePoints(xs, Ps, g.Params(relTol=0.0, absTol=0.0))


def test_params_limits_give_honest_statuses():
    """maxIterations = 1 and a tiny timeLimit are valid: the result is usable and its bound holds."""
    Ps, xs, _ = _scene("limits", n_views=5, n_points=10, sigma=5.0)
    for p in (_params(maxIterations=1, relTol=1e-6), g.Params(timeLimit=1e-9, relTol=1e-6)):
        X3, rep = g.triangulatePoints(xs, Ps, p)
        for j in range(10):
            s = rep.itemStatus[j]
            assert s in (g.STATUS_OPTIMAL, g.STATUS_ITERATION_LIMIT, g.STATUS_TIME_LIMIT), rep.itemMessage[j]
            assert rep.itemLowerBound[j] <= rep.itemCost[j] * (1 + 1e-9) + 1e-12
            if s == g.STATUS_OPTIMAL:
                assert rep.itemCost[j] - rep.itemLowerBound[j] <= max(p.absTol, p.relTol * rep.itemCost[j]) * 1.000001
            assert np.all(np.isfinite(X3[:, j]))  # usable
            seen = [v for v in range(5) if np.isfinite(xs[v][0, j])]
            c = G.cost([Ps[v] for v in seen], [xs[v][:, [j]] for v in seen], X3[:, [j]])[0]
            assert c == pytest.approx(rep.itemCost[j], rel=1e-6)


def test_max_reproj_error_restricts_the_problem():
    """With γ below the optimum's largest residual there is no accepted point: infeasible, honestly."""
    Ps, xs, _ = _scene("gamma", n_views=3, n_points=4, sigma=3.0)
    X3, rep = g.triangulatePoints(xs, Ps, _params())
    _assert_solved(Ps, xs, X3, rep, np.arange(4))
    X3g, repg = g.triangulatePoints(xs, Ps, _params(maxReprojError=1e-3))
    for j in range(4):
        assert repg.itemStatus[j] == g.STATUS_INFEASIBLE, repg.itemMessage[j]
        assert np.all(np.isnan(X3g[:, j]))
    # A generous γ changes nothing.
    X3h, reph = g.triangulatePoints(xs, Ps, _params(maxReprojError=1e3))
    assert np.allclose(reph.itemCost, rep.itemCost, rtol=0.011)


# --- progress callback, cancellation, exceptions, the GIL -----------------------------------

def _big_batch(n_points=3000):
    Ps, xs, _ = _scene("big_batch", n_views=5, n_points=n_points, sigma=1.0)
    return Ps, xs


def test_progress_callback_is_called_with_done_and_total():
    Ps, xs = _big_batch(600)
    calls, threads = [], set()

    def progress(done, total):
        calls.append((done, total))
        threads.add(threading.get_ident())
        return True

    X3, rep = g.triangulatePoints(xs, Ps, _params(numThreads=2), progress=progress)
    assert calls, "the callback was never called"
    assert all(t == 600 for _, t in calls)
    done = [d for d, _ in calls]
    assert done == sorted(done) and all(0 <= d <= 600 for d in done)
    assert done[-1] == 600  # once at the end
    assert threads == {threading.get_ident()}  # from the calling thread
    assert np.all(np.asarray(rep.itemStatus) == g.STATUS_OPTIMAL)


def test_progress_returning_false_cancels():
    Ps, xs = _big_batch()
    calls = []

    def progress(done, total):
        calls.append(done)
        return False

    t0 = time.time()
    X3, rep = g.triangulatePoints(xs, Ps, _params(numThreads=1), progress=progress)
    elapsed = time.time() - t0
    status = np.asarray(rep.itemStatus)
    assert calls and calls[0] < 3000, "the batch finished before the first callback: make it bigger"
    cancelled = status == g.STATUS_INVALID_INPUT
    assert cancelled.sum() > 0
    assert all("cancel" in rep.itemMessage[j].lower() for j in np.flatnonzero(cancelled))
    assert np.all(np.isnan(X3[:, cancelled]))
    finished = np.flatnonzero(~cancelled)
    if finished.size:
        _assert_solved(Ps, xs, X3, rep, finished)
    assert rep.status != g.STATUS_OPTIMAL
    # Cancelling stops the work: far less than the whole batch's time.
    X3f, repf = g.triangulatePoints(xs, Ps, _params(numThreads=1))
    assert elapsed < 0.5 * repf.timeTotal + 0.3


class _Boom(RuntimeError):
    pass


@pytest.mark.parametrize("threads", [1, 2])
def test_exception_in_progress_callback_propagates(threads):
    Ps, xs = _big_batch(600)

    def progress(done, total):
        raise _Boom("boom at %d of %d" % (done, total))

    with pytest.raises(_Boom, match="boom at"):
        g.triangulatePoints(xs, Ps, _params(numThreads=threads), progress=progress)
    # The module still works afterwards.
    X3, rep = g.triangulatePoints([x[:, :5] for x in xs], Ps, _params())
    assert np.all(np.asarray(rep.itemStatus) == g.STATUS_OPTIMAL)


def test_progress_must_be_callable():
    Ps, xs = _big_batch(10)
    with pytest.raises((TypeError, g.error)):
        g.triangulatePoints(xs, Ps, _params(), progress=42)


def test_gil_is_released_during_solves():
    Ps, xs = _big_batch()
    out = {}

    def work():
        t0 = time.time()
        out["res"] = g.triangulatePoints(xs, Ps, _params(numThreads=1))
        out["t"] = time.time() - t0

    th = threading.Thread(target=work)
    ticks = 0
    th.start()
    while th.is_alive():
        time.sleep(0.005)
        ticks += 1
    th.join()
    assert out["t"] > 0.2, "batch too small to tell"
    # Holding the GIL for the whole solve would leave the main thread ~1 tick.
    assert ticks >= 0.25 * out["t"] / 0.005 * 0.5
