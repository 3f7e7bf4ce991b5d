"""The public projection API (issue 4): layouts, bad input, Params, the Report, and
findHomographyGlobal's conventions against cv2.findHomography.

Bad input (the issue's list, solvePnPGlobal's camera matrix aside): fewer points than the minimal case,
collinear points for a homography, coplanar object points for a 3×4 resection, NaN or Inf, mismatched
lengths, a target dimension larger than the source — a clear ``globalopt.error`` naming the argument,
or, for a degenerate but well-formed input, STATUS_INVALID_INPUT with "degenerate" in the message and
no matrix. Never a crash, a hang or a silent answer.
"""

import time
import zlib

import cv2
import numpy as np
import pytest

import globalopt as g
from oracles import projection as O


def _rng(name):
    return np.random.default_rng(zlib.crc32(name.encode()))


def _params(**kw):
    kw.setdefault("numThreads", 1)
    kw.setdefault("timeLimit", 30.0)
    return g.Params(**kw)


@pytest.fixture(scope="module")
def camera():
    X, x, P = O.resection_scene(_rng("api-camera"), 30)
    M, rep = g.estimateProjectionGlobal(X, x, _params())
    assert rep.status == g.STATUS_OPTIMAL
    return X, x, M, rep


@pytest.fixture(scope="module")
def homography():
    src, dst, H, _ = O.homography_scene(_rng("api-homography"), 25)
    M, rep = g.estimateProjectionGlobal(src, dst, _params())
    assert rep.status == g.STATUS_OPTIMAL
    return src, dst, M, rep


# --- layouts ---------------------------------------------------------------------------------------

def _same(M, rep, M0, rep0, rel=1e-9):
    assert rep.status == g.STATUS_OPTIMAL, rep.brief()
    assert rep.cost == pytest.approx(rep0.cost, rel=rel)
    assert np.allclose(M, M0, rtol=0, atol=1e-6 if rel > 1e-6 else 1e-9)


HOMOGRAPHY_LAYOUTS = {
    "Nx2 float64": lambda a: np.ascontiguousarray(a, dtype=np.float64),
    "Nx2 float32": lambda a: a.astype(np.float32),
    "Nx1x2 float64": lambda a: a.reshape(-1, 1, 2),
    "Nx1x2 float32": lambda a: a.astype(np.float32).reshape(-1, 1, 2),
    "1xNx2 float32": lambda a: a.astype(np.float32).reshape(1, -1, 2),
    "list": lambda a: a.tolist(),
    "list of tuples": lambda a: [tuple(p) for p in a],
    "Fortran order": lambda a: np.asfortranarray(a),
    "strided view": lambda a: np.repeat(a, 2, axis=0)[::2],
}


@pytest.mark.parametrize("layout", list(HOMOGRAPHY_LAYOUTS))
def test_homography_layouts(homography, layout):
    src, dst, M0, rep0 = homography
    f = HOMOGRAPHY_LAYOUTS[layout]
    rel = 1e-4 if "float32" in layout else 1e-9
    M, rep = g.estimateProjectionGlobal(f(src), f(dst), _params())
    _same(M, rep, M0, rep0, rel)
    H, mask = g.findHomographyGlobal(f(src), f(dst))
    assert mask.shape == (len(src), 1) and mask.dtype == np.uint8
    assert np.allclose(H, M0 / M0[2, 2], rtol=1e-4 if rel > 1e-6 else 1e-7, atol=1e-9)


CAMERA_LAYOUTS = {  # (object points, image points)
    "Nx3 float64": lambda X, x: (np.ascontiguousarray(X), np.ascontiguousarray(x)),
    "Nx3 float32": lambda X, x: (X.astype(np.float32), x.astype(np.float32)),
    # std::vector<Point3f> / cv2's usual object-point layout, promised by projection.hpp
    "Nx1x3 float32": lambda X, x: (X.astype(np.float32).reshape(-1, 1, 3), x.astype(np.float32).reshape(-1, 1, 2)),
    "Nx1x3 float64": lambda X, x: (X.reshape(-1, 1, 3), x.reshape(-1, 1, 2)),
    "list": lambda X, x: (X.tolist(), x.tolist()),
}


@pytest.mark.parametrize("layout", list(CAMERA_LAYOUTS))
def test_camera_layouts(camera, layout):
    X, x, M0, rep0 = camera
    Xl, xl = CAMERA_LAYOUTS[layout](X, x)
    M, rep = g.estimateProjectionGlobal(Xl, xl, _params())
    _same(M, rep, M0, rep0, 1e-4 if "float32" in layout else 1e-9)


def test_integer_pixel_coordinates(homography):
    """cv2 takes integer point arrays; so do we (they are converted, not rejected or misread)."""
    src, dst, _, _ = homography
    si, di = np.round(src).astype(np.int32), np.round(dst).astype(np.int32)
    M, rep = g.estimateProjectionGlobal(si, di, _params())
    assert rep.status == g.STATUS_OPTIMAL
    assert rep.cost == pytest.approx(O.cost(M, si, di), rel=1e-6)
    H, mask = g.findHomographyGlobal(si, di)
    assert np.allclose(H, M / M[2, 2], rtol=1e-7, atol=1e-9)


def test_default_params_and_none(homography):
    src, dst, M0, rep0 = homography
    M1, r1 = g.estimateProjectionGlobal(src, dst)
    M2, r2 = g.estimateProjectionGlobal(src, dst, None)
    M3, r3 = g.estimateProjectionGlobal(src, dst, g.Params())
    for M, r in ((M1, r1), (M2, r2), (M3, r3)):
        _same(M, r, M0, rep0)


def test_output_matrix_conventions(camera, homography):
    for src, dst, M, rep in (camera, homography):
        assert isinstance(M, np.ndarray) and M.dtype == np.float64 and M.flags.c_contiguous
        assert M.shape == (dst.shape[1] + 1, src.shape[1] + 1)
        assert np.linalg.norm(M) == pytest.approx(1.0, abs=1e-12)
        assert np.all(O.depths(M, src) > 0)


def test_general_dimensions():
    """P³ → P¹, P⁴ → P², P¹ → P¹: any n ≥ m ≥ 1, the (m+1)×(n+1) matrix."""
    rng = _rng("api-dims")
    for n, m in ((3, 1), (4, 2), (1, 1), (2, 2), (3, 3)):
        N = O.min_points(n, m) + 6
        H = rng.normal(size=(m + 1, n + 1))
        H[m] = np.r_[0.1 * rng.normal(size=n), 1.0]
        X = rng.uniform(-1, 1, size=(N, n))
        Y = O.project(H, X) + 0.01 * rng.normal(size=(N, m))
        M, rep = g.estimateProjectionGlobal(X, Y, _params())
        assert rep.status == g.STATUS_OPTIMAL, (n, m, rep.brief(), rep.message)
        assert M.shape == (m + 1, n + 1)
        assert O.in_front(M, X)
        assert rep.cost == pytest.approx(O.cost(M, X, Y), rel=1e-6)
        assert rep.cost <= O.cost(H, X, Y) * (1 + 1e-9)


# --- bad input -------------------------------------------------------------------------------------

def _raises(fn, *words):
    with pytest.raises(g.error) as ei:
        fn()
    msg = str(ei.value)
    for w in words:
        assert w in msg, (w, msg)
    return msg


@pytest.mark.parametrize("n,m,need", [(3, 2, 6), (2, 2, 4), (3, 3, 5), (2, 1, 5), (3, 1, 7), (4, 2, 7)])
def test_too_few_points(n, m, need):
    rng = _rng(f"few-{n}-{m}")
    X, Y = rng.uniform(-1, 1, (need - 1, n)), rng.uniform(-1, 1, (need - 1, m))
    _raises(lambda: g.estimateProjectionGlobal(X, Y, _params()), "src", f"at least {need}")
    X, Y = rng.uniform(-1, 1, (need, n)), rng.uniform(-1, 1, (need, m))
    M, rep = g.estimateProjectionGlobal(X, Y, _params())  # the minimal count is accepted
    assert rep.status in (g.STATUS_OPTIMAL, g.STATUS_INVALID_INPUT, g.STATUS_NUMERICAL_ERROR), rep.brief()


def test_collinear_homography_points_are_degenerate(homography):
    src, dst, _, _ = homography
    line = np.column_stack([src[:, 0], 0.5 * src[:, 0] + 10.0])
    for s, d in ((line, dst), (line[:4], dst[:4])):
        M, rep = g.estimateProjectionGlobal(s, d, _params())
        assert M is None
        assert rep.status == g.STATUS_INVALID_INPUT and "degenerate" in rep.message, rep.brief()
        H, mask, rep2 = g.findHomographyGlobal(s, d, return_report=True)
        assert H is None and rep2.status == g.STATUS_INVALID_INPUT and "degenerate" in rep2.message


def test_repeated_points_are_degenerate(homography):
    src, dst, _, _ = homography
    s, d = np.vstack([src[:3]] * 4), np.vstack([dst[:3]] * 4)  # 12 rows, 3 distinct points
    M, rep = g.estimateProjectionGlobal(s, d, _params())
    assert M is None and rep.status == g.STATUS_INVALID_INPUT and "degenerate" in rep.message


@pytest.mark.parametrize("plane", ["z=0", "tilted"])
def test_coplanar_object_points_are_degenerate(camera, plane):
    X, x, _, _ = camera
    if plane == "z=0":
        Xp = np.column_stack([X[:, :2], np.zeros(len(X))])
    else:
        Xp = np.column_stack([X[:, :2], 0.3 * X[:, 0] - 0.2 * X[:, 1] + 0.1])
    t0 = time.perf_counter()
    M, rep = g.estimateProjectionGlobal(Xp, x, _params())
    assert time.perf_counter() - t0 < 30
    assert M is None
    assert rep.status == g.STATUS_INVALID_INPUT and "degenerate" in rep.message, rep.brief()


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("where", ["src", "dst"])
def test_non_finite_values(camera, bad, where):
    X, x, _, _ = camera
    X, x = X.copy(), x.copy()
    (X if where == "src" else x)[3, 1] = bad
    _raises(lambda: g.estimateProjectionGlobal(X, x, _params()), where, "non-finite")


@pytest.mark.parametrize("bad", [np.nan, np.inf])
@pytest.mark.parametrize("where", ["srcPoints", "dstPoints"])
def test_non_finite_values_find_homography(homography, bad, where):
    src, dst, _, _ = homography
    src, dst = src.copy(), dst.copy()
    (src if where == "srcPoints" else dst)[2, 0] = bad
    _raises(lambda: g.findHomographyGlobal(src, dst), where)


def test_mismatched_lengths(camera, homography):
    X, x, _, _ = camera
    _raises(lambda: g.estimateProjectionGlobal(X, x[:-1], _params()), "src", "dst")
    src, dst, _, _ = homography
    _raises(lambda: g.findHomographyGlobal(src[:-2], dst), "srcPoints", "dstPoints")
    _raises(lambda: g.findHomographyGlobal(src, dst[:-1], cv2.RANSAC), "srcPoints", "dstPoints")


def test_target_dimension_larger_than_source(camera):
    X, x, _, _ = camera
    _raises(lambda: g.estimateProjectionGlobal(x, X, _params()), "src", "dst")
    _raises(lambda: g.estimateProjectionGlobal(x[:, :1], x, _params()), "src", "dst")


def test_malformed_arrays(camera, homography):
    X, x, _, _ = camera
    _raises(lambda: g.estimateProjectionGlobal(np.zeros((0, 3)), np.zeros((0, 2)), _params()), "src")
    _raises(lambda: g.estimateProjectionGlobal(X.ravel(), x.ravel(), _params()), "src")
    _raises(lambda: g.estimateProjectionGlobal(X, np.zeros((len(X), 0)), _params()), "dst")
    _raises(lambda: g.estimateProjectionGlobal(X[None, :, :, None].repeat(2, axis=0), x, _params()), "src")
    src, dst, _, _ = homography
    _raises(lambda: g.findHomographyGlobal(np.zeros((0, 2)), np.zeros((0, 2))), "srcPoints")
    _raises(lambda: g.findHomographyGlobal(X, x), "srcPoints")  # 3-D source points


def test_near_degenerate_input_ends(camera, homography):
    """Almost collinear / almost coplanar (1e-7 off): an answer or a status, quickly — never a hang."""
    rng = _rng("near-degenerate")
    src, dst, _, _ = homography
    near_line = np.column_stack([src[:, 0], 0.5 * src[:, 0] + 10 + 1e-7 * rng.normal(size=len(src))])
    X, x, _, _ = camera
    near_plane = np.column_stack([X[:, :2], 1e-7 * rng.normal(size=len(X))])
    for s, d in ((near_line, dst), (near_plane, x)):
        t0 = time.perf_counter()
        M, rep = g.estimateProjectionGlobal(s, d, _params(timeLimit=10.0))
        assert time.perf_counter() - t0 < 20
        if M is not None:
            assert O.in_front(M, s) and rep.cost == pytest.approx(O.cost(M, s, d), rel=1e-6)
            assert rep.lowerBound <= rep.cost
        else:
            assert rep.status != g.STATUS_OPTIMAL and rep.message


# --- Params ----------------------------------------------------------------------------------------

BAD_PARAMS = [
    ("norm", 3), ("norm", -1), ("relTol", -0.1), ("relTol", 1.0), ("relTol", float("nan")),
    ("absTol", -1e-9), ("absTol", float("inf")), ("maxIterations", 0), ("maxIterations", -5),
    ("timeLimit", -1.0), ("timeLimit", float("inf")), ("maxReprojError", -0.5),
    ("maxReprojError", float("nan")), ("localSolver", 7), ("numThreads", -1),
]


@pytest.mark.parametrize("field,value", BAD_PARAMS)
def test_params_out_of_range_raise(homography, field, value):
    src, dst, _, _ = homography
    p = g.Params(**{field: value})
    assert not p.isValid()
    _raises(lambda: g.estimateProjectionGlobal(src, dst, p), field)
    _raises(lambda: g.findHomographyGlobal(src, dst, params=p), field)


def test_params_zero_tolerances_raise(homography):
    src, dst, _, _ = homography
    p = g.Params(relTol=0.0, absTol=0.0)
    assert not p.isValid()
    _raises(lambda: g.estimateProjectionGlobal(src, dst, p), "absTol")


def test_params_limits_give_truthful_statuses():
    """maxIterations = 1 on an instance that needs splits: ITERATION_LIMIT with a usable, honest
    incumbent; maxReprojError below every possible residual: INFEASIBLE and no matrix."""
    src = np.array([[0, 0], [100, 0], [100, 100], [0, 100], [50, 50]], float)
    dst = np.array([[0, 0], [100, 0], [0, 100], [100, 100], [50, 50]], float) + 1.0
    M, full = g.estimateProjectionGlobal(src, dst, _params(norm=g.NORM_L2_L1))
    assert full.status == g.STATUS_OPTIMAL and full.iterations > 1, full.brief()
    M, rep = g.estimateProjectionGlobal(src, dst, _params(norm=g.NORM_L2_L1, maxIterations=1))
    assert rep.status == g.STATUS_ITERATION_LIMIT and rep.iterations == 1, rep.brief()
    assert M is not None and O.in_front(M, src)
    assert rep.cost == pytest.approx(O.cost(M, src, dst, "L2_L1"), rel=1e-6)
    assert rep.lowerBound <= full.cost * (1 + 1e-9) and rep.cost >= full.lowerBound
    X, x, _ = O.resection_scene(_rng("tight-gamma"), 30)
    M, rep = g.estimateProjectionGlobal(X, x, _params(maxReprojError=0.01))
    assert M is None and rep.status == g.STATUS_INFEASIBLE and rep.message, rep.brief()


# --- the Report ------------------------------------------------------------------------------------

def test_report_fields(camera):
    X, x, M, rep = camera
    assert rep.status == g.STATUS_OPTIMAL
    assert 0 <= rep.lowerBound <= rep.cost and rep.gap == pytest.approx(rep.cost - rep.lowerBound, abs=1e-12)
    assert rep.iterations >= 0 and rep.nodes >= 1 and rep.socpSolves >= 1 and rep.socpIterations >= rep.socpSolves
    for t in (rep.timeTotal, rep.timeSocp, rep.timePolish, rep.timeInit):
        assert np.isfinite(t) and t >= 0
    b = rep.brief()
    assert isinstance(b, str) and "OPTIMAL" in b


@pytest.mark.parametrize("case", ["resection100_l1", "bow_tie5_l2l1", "homography25"])
def test_report_phase_times_within_total(case):
    """Every phase is part of the run: timeSocp, timePolish and timeInit are each ≤ timeTotal."""
    if case == "resection100_l1":
        X, x, _ = O.resection_scene(_rng("phase-times"), 100)
        src, dst, p = X, x, _params(norm=g.NORM_L1_L1)
    elif case == "bow_tie5_l2l1":
        src = np.array([[0, 0], [100, 0], [100, 100], [0, 100], [50, 50]], float)
        dst = np.array([[0, 0], [100, 0], [0, 100], [100, 100], [50, 50]], float) + 1.0
        p = _params(norm=g.NORM_L2_L1)
    else:
        src, dst, _, _ = O.homography_scene(_rng("phase-times-h"), 25)
        p = _params()
    t0 = time.perf_counter()
    M, rep = g.estimateProjectionGlobal(src, dst, p)
    wall = time.perf_counter() - t0
    assert rep.timeTotal <= wall * 1.001 + 1e-4
    for name in ("timeSocp", "timePolish", "timeInit"):
        assert getattr(rep, name) <= rep.timeTotal * 1.001 + 1e-5, (name, rep.brief())


# --- findHomographyGlobal vs cv2.findHomography ----------------------------------------------------

METHODS = {"0": 0, "RANSAC": cv2.RANSAC, "LMEDS": cv2.LMEDS, "RHO": cv2.RHO, "USAC_DEFAULT": cv2.USAC_DEFAULT}


@pytest.mark.parametrize("method", list(METHODS))
def test_fewer_than_four_points_as_cv2(homography, method):
    """cv2.findHomography raises for fewer than 4 correspondences (every method); so do we."""
    src, dst, _, _ = homography
    code = METHODS[method]
    for n in (1, 2, 3):
        with pytest.raises(cv2.error):
            cv2.findHomography(src[:n], dst[:n], code)
        with pytest.raises(g.error):
            g.findHomographyGlobal(src[:n], dst[:n], code)


def test_mask_and_return_conventions(homography):
    src, dst, M0, rep0 = homography
    out = g.findHomographyGlobal(src, dst)
    assert isinstance(out, tuple) and len(out) == 2
    H, mask = out
    Hc, mc = cv2.findHomography(src, dst)
    assert H.shape == Hc.shape == (3, 3) and H.dtype == Hc.dtype
    assert mask.shape == mc.shape and mask.dtype == mc.dtype and np.array_equal(mask, mc)  # all ones
    H3, mask3, rep = g.findHomographyGlobal(src, dst, 0, 3.0, None, 2000, 0.995, None, return_report=True)
    assert np.array_equal(H3, H) and np.array_equal(mask3, mask) and rep.status == g.STATUS_OPTIMAL
    assert rep.cost == pytest.approx(rep0.cost, rel=1e-9)
    # the cv2 "mask" output argument is accepted and ignored
    H4, mask4 = g.findHomographyGlobal(src, dst, 0, 3.0, np.zeros((len(src), 1), np.uint8))
    assert np.array_equal(H4, H) and np.array_equal(mask4, mask)
    # keyword arguments by cv2's names
    H5, _ = g.findHomographyGlobal(srcPoints=src, dstPoints=dst, method=cv2.RANSAC, ransacReprojThreshold=2.0,
                                   maxIters=500, confidence=0.99)
    assert H5.shape == (3, 3)


def test_unknown_method_raises_as_cv2(homography):
    src, dst, _, _ = homography
    with pytest.raises(cv2.error):
        cv2.findHomography(src, dst, 12345)
    with pytest.raises(g.error):
        g.findHomographyGlobal(src, dst, 12345)


def test_no_model_gives_none_and_a_zero_mask_as_cv2(homography):
    """Collinear points: cv2's RANSAC finds no model (None, zero mask), and so do we; with method 0
    (degenerate: no estimate) the H is None and, as in cv2 whenever H is empty, the mask all zeros."""
    src, dst, _, _ = homography
    line = np.column_stack([src[:, 0], 0.5 * src[:, 0] + 10.0])
    Hc, mc = cv2.findHomography(line, dst, cv2.RANSAC)
    assert Hc is None and not mc.any()
    H, mask, rep = g.findHomographyGlobal(line, dst, cv2.RANSAC, return_report=True)
    assert H is None and mask.shape == (len(src), 1) and not mask.any() and rep.status != g.STATUS_OPTIMAL
    H, mask, rep = g.findHomographyGlobal(line, dst, 0, return_report=True)
    assert H is None and rep.status == g.STATUS_INVALID_INPUT
    assert mask.shape == (len(src), 1) and mask.dtype == np.uint8 and not mask.any()


def test_params_reach_find_homography(homography):
    src, dst, _, _ = homography
    for norm, name in ((g.NORM_L2_L1, "L2_L1"), (g.NORM_L1_L1, "L1_L1")):
        H, mask, rep = g.findHomographyGlobal(src, dst, params=_params(norm=norm), return_report=True)
        M, rep2 = g.estimateProjectionGlobal(src, dst, _params(norm=norm))
        assert rep.status == g.STATUS_OPTIMAL and rep.cost == pytest.approx(rep2.cost, rel=1e-9)
        assert rep.cost == pytest.approx(O.cost(H, src, dst, name), rel=1e-6)
