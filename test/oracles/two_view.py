"""The exact two-view L2_L2 optimum, independent of globalopt (Hartley & Sturm 1997; H&Z §12.5).

The optimal correction x̂ ↔ x̂' of a match x ↔ x' minimises d(x, x̂)² + d(x', x̂')² subject to
x̂'ᵀ F x̂ = 0. The corrected points lie on a pair of corresponding epipolar lines l(t) ↔ l'(t), a
pencil with one parameter t, and the cost along it is

    s(t) = t² / (1 + f² t²) + (c t + d)² / ((a t + b)² + f'² (c t + d)²)

in coordinates where x and x' are the origin and the epipoles are (1, 0, f) and (1, 0, f'); its
stationary points are the real roots of a degree-6 polynomial g(t) (H&Z eq. 12.7), plus t = ∞.

Every t gives a *valid* corrected pair (the feet of the perpendiculars from x and x' to two
corresponding epipolar lines), so the minimum over any set of t is an honest upper bound on the
optimum, and it is the optimum once the roots of g are included. To be robust to ill-conditioned
roots the candidates here are: the real parts of all six roots, t = ∞, and a dense grid in
θ = arctan t refined by a bounded scalar minimisation around the best grid cells. The cost of the
winner is recomputed from the corrected points themselves (squared distances), not from s(t).

This optimum is *unconstrained*: the corrected pair's 3D point may lie behind a camera; use
:func:`corrected_point_in_front` before comparing it with a method that enforces cheirality.
"""

import cv2
import numpy as np
from scipy.optimize import minimize_scalar

from .geometry import depth_sign, fundamental_from_cameras

_GRID = 721  # θ samples over (−π/2, π/2]


def _frame(F, x1, x2):
    """The H&Z Algorithm 12.1 transformation for one match: T, T', R, R' and (f, f', a, b, c, d)."""
    T1 = np.array([[1.0, 0, -x1[0]], [0, 1, -x1[1]], [0, 0, 1]])
    T2 = np.array([[1.0, 0, -x2[0]], [0, 1, -x2[1]], [0, 0, 1]])
    Fn = np.linalg.inv(T2).T @ F @ np.linalg.inv(T1)
    # Epipoles: F e = 0 (right null vector), e'ᵀ F = 0 (left null vector).
    U, _, Vt = np.linalg.svd(Fn)
    e1, e2 = Vt[-1], U[:, -1]
    e1 = e1 / np.hypot(e1[0], e1[1])
    e2 = e2 / np.hypot(e2[0], e2[1])
    R1 = np.array([[e1[0], e1[1], 0], [-e1[1], e1[0], 0], [0, 0, 1]])
    R2 = np.array([[e2[0], e2[1], 0], [-e2[1], e2[0], 0], [0, 0, 1]])
    Fn = R2 @ Fn @ R1.T
    f1, f2 = e1[2], e2[2]
    a, b, c, d = Fn[1, 1], Fn[1, 2], Fn[2, 1], Fn[2, 2]
    return T1, T2, R1, R2, (f1, f2, a, b, c, d)


def _lines(t, coeffs):
    """The epipolar lines l(t), l'(t) in the normalised frames (t = inf allowed)."""
    f1, f2, a, b, c, d = coeffs
    if np.isinf(t):
        return np.array([f1, 0.0, -1.0]), np.array([-f2 * c, a, c])
    return np.array([t * f1, 1.0, -t]), np.array([-f2 * (c * t + d), a * t + b, c * t + d])


def _foot(line):
    """Closest point to the origin on the line (λ, μ, ν): (−λν, −μν, λ² + μ²)."""
    lam, mu, nu = line
    return np.array([-lam * nu, -mu * nu, lam * lam + mu * mu])


def _s(t, coeffs):
    """s(t) for an array of finite t (may be inf where a line degenerates)."""
    f1, f2, a, b, c, d = coeffs
    with np.errstate(all="ignore"):
        first = t * t / (1.0 + f1 * f1 * t * t)
        q = c * t + d
        second = q * q / ((a * t + b) ** 2 + f2 * f2 * q * q)
        out = first + second
    return np.where(np.isfinite(out), out, np.inf)


def _polynomial(coeffs):
    """g(t) = t((at+b)² + f'²(ct+d)²)² − (ad − bc)(1 + f²t²)²(at+b)(ct+d), highest power first."""
    f1, f2, a, b, c, d = coeffs
    P = np.polynomial.polynomial
    atb = np.array([b, a])
    ctd = np.array([d, c])
    inner = P.polyadd(P.polymul(atb, atb), f2 * f2 * P.polymul(ctd, ctd))
    left = P.polymul([0.0, 1.0], P.polymul(inner, inner))
    one_ft2 = np.array([1.0, 0.0, f1 * f1])
    right = (a * d - b * c) * P.polymul(P.polymul(one_ft2, one_ft2), P.polymul(atb, ctd))
    g = P.polysub(left, right)
    return g[::-1]


def _corrected(t, frame):
    T1, T2, R1, R2, coeffs = frame
    l1, l2 = _lines(t, coeffs)
    y1, y2 = _foot(l1), _foot(l2)
    y1 = np.linalg.inv(T1) @ R1.T @ y1
    y2 = np.linalg.inv(T2) @ R2.T @ y2
    if abs(y1[2]) < 1e-300 or abs(y2[2]) < 1e-300:
        return None
    return y1[:2] / y1[2], y2[:2] / y2[2]


def optimal_correction(F, x1, x2):
    """Exact two-view L2_L2 correction of one match.

    Returns (x̂1, x̂2, cost) with cost = ‖x̂1 − x1‖² + ‖x̂2 − x2‖², x̂2ᵀ F x̂1 = 0.
    """
    x1 = np.asarray(x1, dtype=np.float64)
    x2 = np.asarray(x2, dtype=np.float64)
    frame = _frame(np.asarray(F, dtype=np.float64), x1, x2)
    coeffs = frame[4]
    cands = [np.inf]
    g = _polynomial(coeffs)
    nz = np.flatnonzero(np.abs(g) > 1e-300)
    if nz.size:
        g = g[nz[0]:]
        if g.size > 1:
            cands.extend(np.real(np.roots(g)).tolist())
    theta = np.linspace(-np.pi / 2, np.pi / 2, _GRID)[1:]
    tg = np.tan(theta)
    sg = _s(tg, coeffs)
    best_cells = np.argsort(sg)[:4]
    for k in best_cells:
        lo = theta[max(k - 1, 0)]
        hi = theta[min(k + 1, theta.size - 1)]
        if hi <= lo:
            continue
        res = minimize_scalar(lambda th: float(_s(np.array([np.tan(th)]), coeffs)[0]),
                              bounds=(lo, hi), method="bounded", options={"xatol": 1e-13})
        cands.append(np.tan(res.x))
        cands.append(tg[k])
    best = None
    for t in cands:
        pair = _corrected(t, frame)
        if pair is None:
            continue
        c = float(np.sum((pair[0] - x1) ** 2) + np.sum((pair[1] - x2) ** 2))
        if np.isfinite(c) and (best is None or c < best[2]):
            best = (pair[0], pair[1], c)
    return best


def optimal_corrections(F, x1, x2):
    """:func:`optimal_correction` for 2×N arrays: (x̂1 2×N, x̂2 2×N, cost (N,))."""
    n = x1.shape[1]
    h1 = np.empty((2, n))
    h2 = np.empty((2, n))
    c = np.empty(n)
    for j in range(n):
        h1[:, j], h2[:, j], c[j] = optimal_correction(F, x1[:, j], x2[:, j])
    return h1, h2, c


def correct_matches(P1, P2, x1, x2):
    """cv2.correctMatches on 2×N points with F from the cameras (H&Z §9.2.2).

    Returns (x̂1, x̂2, cost) with cost the squared distance to the corrected points.
    """
    F = fundamental_from_cameras(P1, P2)
    n1, n2 = cv2.correctMatches(F, np.ascontiguousarray(x1.T[None]), np.ascontiguousarray(x2.T[None]))
    h1 = n1[0].T.astype(np.float64)
    h2 = n2[0].T.astype(np.float64)
    c = np.sum((h1 - x1) ** 2, axis=0) + np.sum((h2 - x2) ** 2, axis=0)
    return h1, h2, c


def corrected_point_in_front(P1, P2, h1, h2, rel_inf=1e-9):
    """3D points of corrected pairs (cv2.triangulatePoints, exact for epipolar-consistent pairs) and
    whether each is verifiably in front of both cameras: sign of (P₃·X)·X₄ > 0 for both, and not so
    close to infinity (|X₄| ≤ rel_inf·‖X‖) that the sign is meaningless.

    Returns (X4 4×N, in_front (N,) bool).
    """
    X = cv2.triangulatePoints(np.asarray(P1, np.float64), np.asarray(P2, np.float64),
                              np.ascontiguousarray(h1, dtype=np.float64),
                              np.ascontiguousarray(h2, dtype=np.float64))
    X = X / np.linalg.norm(X, axis=0, keepdims=True)
    finite = np.abs(X[3]) > rel_inf
    ok = finite & (depth_sign(P1, X) > 0) & (depth_sign(P2, X) > 0)
    return X, ok
