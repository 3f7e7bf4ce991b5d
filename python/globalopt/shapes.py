"""Generators of the project's real SOCP shapes (issue 2, item 4), pure numpy/scipy.

Every generator returns a *problem dict* in the solver's standard form (``globalopt.conic``):

    minimise cᵀx  s.t.  A x = b,  G x + s = h,  s ∈ K = R₊^l × SOC(q_1) × … × RSOC(r_1) × …

with keys ``c, A, b, G, h, l, q, r, xlo, xhi`` (A, G scipy CSC, canonical: sorted indices, no
duplicates; SOC (t, x): t ≥ ‖x‖; rotated (u, v, w): 2uv ≥ ‖w‖², u, v ≥ 0) plus metadata
(``name``, ``shape``, ``k``, ``norm``, ``relaxation``, ``box``, ``ref``, ``branch``, ``L``,
``U``, ``lnum``, ``unum``, ``UB_px``, ``gamma_px``, ``n_unknowns``, ``blocks``, and the
private ``_geom`` used by :func:`child_node`). ``conic_args(p)`` gives the positional and
keyword arguments of ``globalopt.conic.solve`` / ``Solver``.

How the node relaxations are built (DESIGN.md §2–§3)
----------------------------------------------------
Geometry. Cameras are K[R|t] with f ≈ 500 px (±10 %), principal point ≈ (320, 240) (±5 px),
image points get 1 px Gaussian noise.

* Triangulation (:func:`triangulation_node`): a point X₀ of a unit-size cloud at the origin,
  k cameras in one of three configurations: an *arc* (centres on a sphere cap of half-angle
  3°–60° at distance 3–8, looking at the cloud with 0.2 jitter), a *turntable* (a circle of
  radius 4–8 around a tilted axis, 30°–360° of coverage, like the dinosaur) or *forward*
  motion (a row of cameras advancing along their optical axis, like the corridor). The
  incumbent is the local L2_L2 optimum (Levenberg–Marquardt from X₀). The reference view is
  one whose centre lies behind another camera if there is one, else the view whose epipoles
  are farthest from the observed points (DESIGN §2: that keeps the γ-region bounded).
  The chart: a_ref = third row of P_ref, X = X̂ + N·y with X̂ the homogeneous incumbent
  scaled so a_refᵀX̂ = 1 and N an orthonormal basis of a_ref^⊥, so g_ref ≡ 1 and y = 0 is the
  incumbent; the row X₄ ≥ 0 keeps the chart's orientation (cheirality and boundedness).
* Resection (:func:`resection_node`): k points in a box of half-size 1 (sometimes flattened
  to near-planar) at depth 5–10 in front of a random camera. The incumbent is the local
  L2_L2 optimum over the 11 entries of H (LM from the truth). The normalisation of DESIGN §2:
  source points translated so X_1 is the origin, H₃₄ = 1, so g_1 ≡ 1 (point 1 is the reference
  term); unknowns y = the 11 free entries of H minus the incumbent's.

Scaling (DESIGN §2, "numbers O(1)"): every term's homogeneous data is scaled by a positive
factor so its denominator is 1 at the incumbent (a camera, resp. a source point, is defined only
up to positive scale); residuals are in units of the incumbent's γ (γ = √UB for L2_L2, UB for
L2_L1 / L1_L1, floored at 0.05 px), so the incumbent costs 1 (UB = 1 in the SOCP's units).
The unknowns are rescaled too: triangulation *whitens* y (y = V S⁻¹ ỹ from the SVD of the
stacked residual Jacobian: one unit of ỹ moves the residual vector by one γ; the 3 unknowns
are dense in every row anyway); resection scales each of the 11 unknowns by the inverse norm of
its Jacobian column (diagonal, so the rows keep their sparsity: each term touches the 4
entries of each row of H it uses).

Every term i is then e_i(ỹ) = E_i ỹ + e0_i ∈ R², g_i(ỹ) = a_iᵀ ỹ + b_i with g_i(0) = 1.

Node box. Denominator intervals [L_i, U_i] (i ≠ ref) by one of:
  ``"relative"``  every interval independently 1 − U(5 %, 30 %) … 1 + U(5 %, 30 %);
  ``"branch"``    a mid-B&B node: the branching set B (numerical rank r ≤ 3 of the
                  denominators, chosen by column-pivoted QR as in DESIGN §4) gets intervals of
                  half-width 5–30 % whose centre is shifted by up to 0.8 half-widths (so the
                  incumbent may lie outside — some of these nodes are infeasible); every other
                  denominator gets the exact interval-arithmetic image of B's box, intersected
                  with a stored ±20–60 % interval;
  ``"gamma"``     a root (or, half the time, a child of the root: one interval halved) box from
                  the γ-region {ratio_j ≤ γ ∀j} (DESIGN §5) of the branching set, propagated.
                  The L2 region ‖e_j‖ ≤ g_j is outer-approximated by the octagon
                  |e₁|, |e₂| ≤ g, |e₁ ± e₂| ≤ √2·g and solved as LPs (a superset, so still a
                  valid box); L1_L1's region is exactly polyhedral.
Lower ends are floored at 0.05. Numerator bounds: u_i = UB·U_i (UB = 1 in these units;
u_ref = UB), l_i = 0 (``numerator_lower=True`` sets l_i = 30–90 % of the term's value at the
incumbent instead: not a valid B&B bound, it only exercises the envelope's l > 0 cone).

Relaxations of the node (variables: ỹ, then per term):
  ``"envelope"`` (DESIGN §3, every norm): min t_ref + Σ_{i≠ref} (r'_i + r''_i) with the
      epigraph f_i ≤ t_i (L2_L2: rotated (t/√2, g/√2, e) i.e. t·g ≥ ‖e‖²; L2_L1: SOC (t, e);
      L1_L1: −w ≤ e ≤ w, w₁ + w₂ ≤ t), l_i ≤ t_i ≤ u_i, L_i ≤ g_i ≤ U_i, and with
      λ = (u − t)/(u − l): λL ≤ s' ≤ λU, (1−λ)L ≤ g − s' ≤ (1−λ)U (4 orthant rows), the rotated
      cone (r''/√2, (g − s')/√2, (1−λ)√u) and, if l > 0, (r'/√2, s'/√2, λ√l) (with l = 0, r' ≡ 0
      and is dropped). The reference term is convex: its epigraph only, g_ref = 1.
  ``"secant"`` (L2_L2 only): min t_ref + Σ ρ_i, rotated (ρ/√2, ((U+L)g − UL)/√2, e), L ≤ g ≤ U,
      no numerator bounds.
  ``"linear"``: min t_ref + Σ t_i/U_i with the epigraph, 0 ≤ t_i ≤ u_i, L ≤ g ≤ U.
  Triangulation adds the row X₄(ỹ) ≥ 0 (normalised to a unit row).
  Row order: orthant rows, then SOC blocks, then rotated blocks (term order within each).

Variable bounds xlo/xhi (DESIGN §3: they make the certified bound finite; no extra rows). They
hold on every feasible point, or at least on every optimal point of the SOCP: t_i ∈ [l_i, u_i],
s'_i ∈ [0, U_i], r''_i ∈ [0, u_i/L_i], r'_i ∈ [0, l_i/L_i] (r', r'' sit on their cone boundary
at an optimum), w_ij ∈ [0, u_i]; ỹ in a box around the polyhedron L ≤ g ≤ U, |e_ij| ≤ ē_i,
where ē_i = √(u_i U_i) (L2_L2) or u_i (L1 norms) is implied by the numerator bound: with v = Mỹ
the stacked row values, each in a known interval, and W a left inverse of M (weighted least
squares), ỹ = Wv lies in the interval-arithmetic box of W·[v] (padded for rounding; nearly as
tight as the LPs min/max ỹ_j, much cheaper). The secant relaxation has no numerator bound: there ē_i = √V·U_i,
ρ_i, t_ref ∈ [0, V] with V the relaxation's value at a feasible point (the incumbent if it is in
the box, else an LP point), which every optimum beats.

:func:`child_node` splits a node's widest (relative width) branching interval at its middle and
rebuilds the relaxation with *the same sparsity pattern* (for ``Solver.update_*`` warm starts);
:func:`rebox` does the same for any box; :func:`true_cost` evaluates the node's fractional cost.

:func:`random_socp` builds generic random SOCP/LPs of mixed cones (rotated included) from a known
primal–dual pair: optimal (strictly complementary, mixed boundary/interior blocks), primal
infeasible (a Farkas certificate built in), or dual infeasible (an improving ray built in).

:func:`soc_form` converts rotated cones to SOC with (u, v, w) ↦ ((u+v)/√2, (u−v)/√2, w) (exact),
:func:`solve_clarabel` / :func:`solve_qoco` run the peers (imported lazily) on a problem dict, and
:func:`parse_cbf` is an independent CBF reader (our ``#@XBOUNDS`` comments included).

Seeds: :func:`rng_for` makes a numpy Generator from an int or from any string (SHA-256), so a
test name is a reproducible seed.
"""

import hashlib
import math

import numpy as np
import scipy.sparse as sp
from scipy.linalg import qr as _qr
from scipy.optimize import least_squares, linprog

NORMS = ("L2_L2", "L2_L1", "L1_L1")
RELAXATIONS = ("envelope", "secant", "linear")
BOXES = ("relative", "branch", "gamma")
TRIANGULATION_K = (2, 5, 10, 36)
RESECTION_K = (6, 20, 50, 100, 300)

_S2 = math.sqrt(2.0)
_GAMMA_FLOOR_PX = 0.05
_L_FLOOR = 0.05


def rng_for(seed):
    """numpy Generator from an int, or from any string/tuple (hashed with SHA-256)."""
    if isinstance(seed, (int, np.integer)):
        return np.random.default_rng(int(seed))
    digest = hashlib.sha256(repr(seed).encode()).digest()
    return np.random.default_rng(int.from_bytes(digest[:8], "little"))


# ----------------------------------------------------------------------------------------------
# The standard-form builder
# ----------------------------------------------------------------------------------------------

class _Builder:
    """Collects variables and affine rows; an expression is (idx, coef, const)."""

    def __init__(self):
        self.lo, self.hi, self.cost, self.names = [], [], [], []
        self.blocks = {"nonneg": [], "soc": [], "rsoc": []}

    def var(self, name, lo, hi, cost=0.0):
        self.lo.append(float(lo))
        self.hi.append(float(hi))
        self.cost.append(float(cost))
        self.names.append(name)
        return len(self.lo) - 1

    def vars(self, name, n, lo, hi):
        return np.array([self.var(f"{name}{j}", lo[j], hi[j]) for j in range(n)], dtype=int)

    def nonneg(self, expr):
        self.blocks["nonneg"].append([expr])

    def soc(self, exprs):
        self.blocks["soc"].append(list(exprs))

    def rsoc(self, exprs):
        self.blocks["rsoc"].append(list(exprs))

    def finish(self):
        rows, cols, vals, h = [], [], [], []
        q, r = [], []
        m = 0
        for kind in ("nonneg", "soc", "rsoc"):
            for blk in self.blocks[kind]:
                for idx, coef, const in blk:
                    idx = np.asarray(idx, dtype=int)
                    coef = np.asarray(coef, dtype=float)
                    rows.append(np.full(idx.size, m))
                    cols.append(idx)
                    vals.append(-coef)          # s = h − Gx = const + coef·x
                    h.append(float(const))
                    m += 1
                if kind == "soc":
                    q.append(len(blk))
                elif kind == "rsoc":
                    r.append(len(blk))
        n = len(self.lo)
        G = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(m, n)).tocsc()
        G.sum_duplicates()
        G.sort_indices()
        return dict(c=np.array(self.cost), A=sp.csc_matrix((0, n)), b=np.zeros(0), G=G,
                    h=np.array(h), l=len(self.blocks["nonneg"]), q=q, r=r,
                    xlo=np.array(self.lo), xhi=np.array(self.hi))


def _aff(*parts, const=0.0):
    """Affine expression from (idx, coef) pairs."""
    idx = np.concatenate([np.atleast_1d(np.asarray(p[0], dtype=int)) for p in parts])
    coef = np.concatenate([np.atleast_1d(np.asarray(p[1], dtype=float)) for p in parts])
    return idx, coef, float(const)


# ----------------------------------------------------------------------------------------------
# Geometry → terms e_i = E_i ỹ + e0_i, g_i = a_iᵀ ỹ + b_i
# ----------------------------------------------------------------------------------------------

class _Terms:
    """The fractional program in the node's chart (all in γ units, g_i(0) = 1)."""

    def __init__(self, shape, E, e0, a, b, ref, extra, UB, gamma_px, UB_px, info):
        self.shape, self.E, self.e0, self.a, self.b = shape, E, e0, a, b
        self.ref, self.extra = ref, extra
        self.UB, self.gamma_px, self.UB_px, self.info = UB, gamma_px, UB_px, info
        self.k, self.n = a.shape

    def term_values(self, norm, y=None):
        y = np.zeros(self.n) if y is None else y
        e = self.E @ y + self.e0
        g = self.a @ y + self.b
        if norm == "L2_L2":
            return np.sum(e * e, axis=1) / g ** 2
        if norm == "L2_L1":
            return np.linalg.norm(e, axis=1) / g
        return np.sum(np.abs(e), axis=1) / g


def _look_at(C, target, rng):
    z = target - C
    z /= np.linalg.norm(z)
    up = rng.normal(size=3) * 0.1 + np.array([0.0, -1.0, 0.0])
    x = np.cross(up, z)
    if np.linalg.norm(x) < 1e-6:
        x = np.cross(np.array([1.0, 0, 0]), z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.vstack([x, y, z])
    return R, -R @ C


def _intrinsics(rng):
    f = 500.0 * rng.uniform(0.9, 1.1)
    return np.array([[f, 0, 320 + rng.normal(0, 5)], [0, f, 240 + rng.normal(0, 5)], [0, 0, 1.0]])


def _rot_axis_angle(axis, ang):
    axis = axis / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(ang) * K + (1 - math.cos(ang)) * K @ K


def _random_unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _project(P, X):
    x = P @ np.append(X, 1.0)
    return x[:2] / x[2], x[2]


def _triangulation_geometry(k, rng):
    """k cameras seeing one point X0; returns (Ps, x (k×2), X0, config)."""
    for _attempt in range(100):
        X0 = rng.uniform(-1, 1, size=3) * 0.8
        config = "arc" if k == 2 else rng.choice(["arc", "turntable", "forward"], p=[0.5, 0.3, 0.2])
        Ps = []
        if config == "arc":
            d0 = _random_unit(rng)
            half = math.radians(rng.uniform(3, 60))
            for _ in range(k):
                ax = np.cross(d0, _random_unit(rng))
                Rm = _rot_axis_angle(ax, rng.uniform(0, half))
                C = (Rm @ d0) * rng.uniform(3, 8)
                Kc = _intrinsics(rng)
                R, t = _look_at(C, rng.normal(size=3) * 0.2, rng)
                Ps.append(Kc @ np.hstack([R, t[:, None]]))
        elif config == "turntable":
            axis = np.array([0, 0, 1.0]) + rng.normal(size=3) * 0.2
            axis /= np.linalg.norm(axis)
            u = np.cross(axis, _random_unit(rng))
            u /= np.linalg.norm(u)
            radius = rng.uniform(4, 8)
            elev = math.radians(rng.uniform(-20, 40))
            cover = math.radians(rng.uniform(30, 360))
            angles = np.linspace(0, cover, k, endpoint=cover < 2 * math.pi - 1e-9) \
                + rng.normal(0, 0.02, size=k)
            for ang in angles:
                dvec = _rot_axis_angle(axis, ang) @ u
                C = radius * (math.cos(elev) * dvec + math.sin(elev) * axis)
                Kc = _intrinsics(rng)
                R, t = _look_at(C, rng.normal(size=3) * 0.2, rng)
                Ps.append(Kc @ np.hstack([R, t[:, None]]))
        else:  # forward motion along direction d, the cloud ahead
            d = _random_unit(rng)
            start = rng.uniform(6, 12)
            step = rng.uniform(0.05, 0.4) * min(1.0, 4.0 / k)
            lateral = np.cross(d, _random_unit(rng))
            lateral /= np.linalg.norm(lateral)
            for j in range(k):
                C = -d * (start - j * step) + lateral * rng.normal(0, 0.1) + rng.normal(size=3) * 0.03
                Kc = _intrinsics(rng)
                R, t = _look_at(C, C + d * 5 + rng.normal(size=3) * 0.2, rng)
                Ps.append(Kc @ np.hstack([R, t[:, None]]))
        ok = True
        xs = []
        for P in Ps:
            x, depth = _project(P, X0)
            if depth < 0.5 or not (-150 < x[0] < 790 and -150 < x[1] < 630):
                ok = False
                break
            xs.append(x)
        if ok:
            xs = np.array(xs) + rng.normal(0, 1.0, size=(k, 2))
            return Ps, xs, X0, str(config)
    raise RuntimeError("could not place the cameras")


def _cost_px(r, norm):
    if norm == "L2_L2":
        return float(np.sum(r * r))
    if norm == "L2_L1":
        return float(np.sum(np.linalg.norm(r, axis=1)))
    return float(np.sum(np.abs(r)))


def _gamma(UB_px, norm):
    g = math.sqrt(UB_px) if norm == "L2_L2" else UB_px
    return max(g, _GAMMA_FLOOR_PX)


def _triangulation_terms(k, rng, norm):
    Ps, xs, X0, config = _triangulation_geometry(k, rng)

    def resid(X):
        out = []
        for P, x in zip(Ps, xs):
            p, _ = _project(P, X)
            out.append(p - x)
        return np.concatenate(out)

    sol = least_squares(resid, X0, method="lm", xtol=1e-14, ftol=1e-14, gtol=1e-14)
    Xi = sol.x
    if min(_project(P, Xi)[1] for P in Ps) <= 0:
        Xi = X0
    r = resid(Xi).reshape(k, 2)
    UB_px = _cost_px(r, norm)
    gamma = _gamma(UB_px, norm)
    UB = UB_px / gamma ** 2 if norm == "L2_L2" else UB_px / gamma

    # Reference view: a centre behind another camera, else the one whose epipoles are farthest
    # from the observed points (DESIGN §2).
    centres = []
    for P in Ps:
        _, _, Vt = np.linalg.svd(P)
        Cv = Vt[-1]
        centres.append(Cv[:3] / Cv[3])
    scores = []
    for i in range(k):
        s = np.inf
        for j in range(k):
            if j == i:
                continue
            x, depth = _project(Ps[j], centres[i])
            if depth < 0:
                s = min(s, 1e9)
            else:
                s = min(s, float(np.linalg.norm(x - xs[j])))
        scores.append(s)
    ref = int(np.argmax(scores))

    a_ref = Ps[ref][2]
    Xh = np.append(Xi, 1.0)
    Xh = Xh / (a_ref @ Xh)                       # a_refᵀ X̂ = 1, X̂₄ > 0 (depth > 0)
    _, _, Vt = np.linalg.svd(a_ref[None, :])
    N = Vt[1:].T                                  # 4×3, a_refᵀ N = 0
    E = np.zeros((k, 2, 3))
    e0 = np.zeros((k, 2))
    a = np.zeros((k, 3))
    b = np.ones(k)
    for i, (P, x) in enumerate(zip(Ps, xs)):
        scale = 1.0 / (P[2] @ Xh)                # camera depth 1 at the incumbent
        Pi = P * scale
        num = np.vstack([Pi[0] - x[0] * Pi[2], Pi[1] - x[1] * Pi[2]]) / gamma
        E[i] = num @ N
        e0[i] = num @ Xh
        a[i] = Pi[2] @ N
        b[i] = Pi[2] @ Xh                         # = 1
    a[ref] = 0.0
    b[ref] = 1.0
    # Whitening of the unknowns.
    J = E.reshape(2 * k, 3)
    _, S, Vt = np.linalg.svd(J, full_matrices=False)
    T = Vt.T / S
    E = E @ T
    a = a @ T
    x4c, x4b = N[3] @ T, Xh[3]                   # X₄ = x4cᵀỹ + x4b ≥ 0
    nrm = np.linalg.norm(x4c)
    extra = [(x4c / nrm, x4b / nrm)]
    info = dict(config=config, X_true=X0, X_incumbent=Xi, cameras=Ps, points=xs, chart_T=T,
                chart_N=N, chart_X=Xh)
    return _Terms("triangulation", E, e0, a, b, ref, extra, UB, gamma, UB_px, info)


def _resection_geometry(k, rng):
    Kc = _intrinsics(rng)
    Rm = _rot_axis_angle(_random_unit(rng), rng.uniform(0, math.pi))
    depth = rng.uniform(5, 10)
    C = -Rm.T @ np.array([0, 0, depth])          # cloud centre at the world origin
    t = -Rm @ C
    P = Kc @ np.hstack([Rm, t[:, None]])
    half = np.ones(3)
    if rng.random() < 0.15:                      # near-planar scene
        half[rng.integers(3)] = 0.05
    X = rng.uniform(-1, 1, size=(k, 3)) * half
    X = X @ _rot_axis_angle(_random_unit(rng), rng.uniform(0, math.pi)).T
    xs = np.array([_project(P, Xj)[0] for Xj in X]) + rng.normal(0, 1.0, size=(k, 2))
    return P, X, xs


def _resection_terms(k, rng, norm):
    P, X, xs = _resection_geometry(k, rng)
    Xt = X - X[0]                                # X_1 at the origin
    Ph = P @ np.block([[np.eye(3), X[0][:, None]], [np.zeros((1, 3)), np.ones((1, 1))]])
    Ph = Ph / Ph[2, 3]                            # H₃₄ = 1 (depth of X_1 > 0)
    Xh = np.hstack([Xt, np.ones((k, 1))])
    free = np.array([j for j in range(12) if j != 11])

    def resid(h11):
        H = np.append(h11, 1.0).reshape(3, 4)
        p = Xh @ H.T
        return ((p[:, :2] / p[:, 2:3]) - xs).ravel()

    sol = least_squares(resid, Ph.ravel()[free], method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    h_inc = sol.x
    H = np.append(h_inc, 1.0).reshape(3, 4)
    if np.min(Xh @ H[2]) <= 0:
        h_inc = Ph.ravel()[free]
        H = Ph
    r = resid(h_inc).reshape(k, 2)
    UB_px = _cost_px(r, norm)
    gamma = _gamma(UB_px, norm)
    UB = UB_px / gamma ** 2 if norm == "L2_L2" else UB_px / gamma

    scale = 1.0 / (Xh @ H[2])                    # point j's depth 1 at the incumbent
    Xs = Xh * scale[:, None]
    M = np.zeros((k, 2, 12))                      # e = M · vec(H) (row-major)
    Ag = np.zeros((k, 12))
    for j in range(k):
        M[j, 0, 0:4] = Xs[j]
        M[j, 0, 8:12] = -xs[j, 0] * Xs[j]
        M[j, 1, 4:8] = Xs[j]
        M[j, 1, 8:12] = -xs[j, 1] * Xs[j]
        Ag[j, 8:12] = Xs[j]
    M /= gamma
    hfull = H.ravel()
    E = M[:, :, free]
    e0 = M @ hfull
    a = Ag[:, free]
    b = Ag @ hfull                               # = 1
    col = np.linalg.norm(E.reshape(2 * k, 11), axis=0)
    D = 1.0 / col
    E = E * D
    a = a * D
    a[0] = 0.0
    b[0] = 1.0
    info = dict(camera_true=P, points3d=X, points2d=xs, H_incumbent=H, unknown_scale=D)
    return _Terms("resection", E, e0, a, b, 0, [], UB, gamma, UB_px, info)


# ----------------------------------------------------------------------------------------------
# Node boxes
# ----------------------------------------------------------------------------------------------

def _branching_set(T):
    idx = [i for i in range(T.k) if i != T.ref]
    Mx = T.a[idx]
    if len(idx) == 0:
        return []
    _, R, piv = _qr(Mx.T, pivoting=True, mode="economic")
    d = np.abs(np.diag(R))
    rank = int(np.sum(d > 1e-9 * max(d[0], 1e-300))) if d.size else 0
    return [idx[p] for p in piv[:rank]]


def _propagate(T, B, L, U):
    """Exact range of every other g_i over the box of g_B, intersected with [L_i, U_i]."""
    if not B:
        return L, U
    AB = T.a[B]                                  # r×n
    for i in range(T.k):
        if i == T.ref or i in B:
            continue
        ci, res, _, _ = np.linalg.lstsq(AB.T, T.a[i], rcond=None)
        if np.linalg.norm(AB.T @ ci - T.a[i]) > 1e-9 * (1 + np.linalg.norm(T.a[i])):
            continue
        const = T.b[i] - ci @ T.b[B]
        lo = const + np.sum(np.minimum(ci * L[B], ci * U[B]))
        hi = const + np.sum(np.maximum(ci * L[B], ci * U[B]))
        L[i] = max(L[i], lo)
        U[i] = min(U[i], hi)
    return L, U


def _gamma_region_box(T, norm, B):
    """LP bounds of g_b (b ∈ B) over (an outer polyhedron of) the γ-region; None if unbounded."""
    n = T.n
    rows, rhs = [], []
    for j in range(T.k):
        E, e0, a, b = T.E[j], T.e0[j], T.a[j], T.b[j]
        # combinations c·e ≤ g  ⇔  (cᵀE − a) y ≤ b − cᵀe0
        if norm == "L1_L1":
            combos = [np.array(c) for c in ((1, 1), (1, -1), (-1, 1), (-1, -1))]
        else:
            combos = [np.array(c, dtype=float) for c in ((1, 0), (-1, 0), (0, 1), (0, -1))]
            combos += [np.array(c) / _S2 for c in ((1, 1), (1, -1), (-1, 1), (-1, -1))]
        for cvec in combos:
            rows.append(cvec @ E - a)
            rhs.append(b - cvec @ e0)
    for coef, const in T.extra:
        rows.append(-coef)
        rhs.append(const)
    Aub, bub = np.array(rows), np.array(rhs)
    L, U = {}, {}
    for i in B:
        for sign in (1.0, -1.0):
            res = linprog(sign * T.a[i], A_ub=Aub, b_ub=bub, bounds=[(None, None)] * n,
                          method="highs")
            if res.status != 0:
                return None
            val = T.a[i] @ res.x + T.b[i]
            if sign > 0:
                L[i] = val
            else:
                U[i] = val
    return L, U


def _node_box(T, rng, norm, box):
    k = T.k
    L = np.ones(k)
    U = np.ones(k)
    nonref = np.array([i for i in range(k) if i != T.ref])
    B = _branching_set(T)
    if box == "gamma":
        gb = _gamma_region_box(T, norm, B)
        if gb is None:
            box = "branch"
        else:
            L[nonref], U[nonref] = 1e-300, 1e300
            for i in B:
                L[i], U[i] = gb[0][i], gb[1][i]
            if rng.random() < 0.5:               # a child of the root: one interval halved
                i = B[int(rng.integers(len(B)))]
                mid = 0.5 * (L[i] + U[i])
                if rng.random() < 0.5:
                    U[i] = mid
                else:
                    L[i] = mid
            L, U = _propagate(T, B, L, U)
            wide = [i for i in nonref if not (U[i] < 1e299 and L[i] > 1e-299)]
            for i in wide:
                L[i], U[i] = 1 - rng.uniform(0.2, 0.6), 1 + rng.uniform(0.2, 0.6)
    if box == "relative":
        L[nonref] = 1 - rng.uniform(0.05, 0.3, size=nonref.size)
        U[nonref] = 1 + rng.uniform(0.05, 0.3, size=nonref.size)
    elif box == "branch":
        L[nonref] = 1 - rng.uniform(0.2, 0.6, size=nonref.size)
        U[nonref] = 1 + rng.uniform(0.2, 0.6, size=nonref.size)
        for i in B:
            w = rng.uniform(0.05, 0.3)
            centre = 1 + rng.uniform(-0.8, 0.8) * w
            L[i], U[i] = centre - w, centre + w
        L, U = _propagate(T, B, L, U)
    L[nonref] = np.maximum(L[nonref], _L_FLOOR)
    U[nonref] = np.maximum(U[nonref], L[nonref] * (1 + 1e-3))
    L[T.ref] = U[T.ref] = 1.0
    return L, U, B, box


# ----------------------------------------------------------------------------------------------
# The relaxation
# ----------------------------------------------------------------------------------------------

def _unknown_box(T, L, U, ebound):
    """A box on ỹ containing the polyhedron L ≤ g ≤ U (i ≠ ref), |e_ij| ≤ ebound_i.

    Every row value v = M ỹ lies in an interval [c − ρ, c + ρ]; with any left inverse W
    (W M = I) ỹ = W v, so |ỹ − W c| ≤ |W| ρ. W is the weighted least-squares left inverse
    (weights 1/ρ²), which makes the box nearly as tight as the LPs min/max ỹ_j at a fraction of
    the cost; it is padded for rounding. Valid whether or not the polyhedron is empty."""
    rows, centre, rad = [], [], []
    for i in range(T.k):
        for d in range(2):
            rows.append(T.E[i, d])
            centre.append(-T.e0[i, d])
            rad.append(ebound[i])
        if i != T.ref:
            rows.append(T.a[i])
            centre.append(0.5 * (L[i] + U[i]) - T.b[i])
            rad.append(0.5 * (U[i] - L[i]))
    M = np.array(rows)
    c = np.array(centre)
    rho = np.maximum(np.array(rad), 1e-12)
    Wt = M / rho[:, None] ** 2
    W = np.linalg.solve(M.T @ Wt, Wt.T)          # n×m, W M = I
    mid = W @ c
    half = np.abs(W) @ rho
    err = np.abs(W @ M - np.eye(T.n)).sum(axis=1) * (np.abs(mid) + half)
    pad = 1e-9 * (1 + np.abs(mid) + half) + 2 * err
    return mid - half - pad, mid + half + pad


def _secant_value_bound(T, L, U):
    """Value of the secant relaxation at a feasible point (incumbent if inside the box)."""
    def value(y):
        e = T.E @ y + T.e0
        g = T.a @ y + T.b
        sec = (U + L) * g - U * L
        vals = np.sum(e * e, axis=1) / np.where(np.arange(T.k) == T.ref, 1.0, sec)
        return float(np.sum(vals))

    y0 = np.zeros(T.n)
    g0 = T.a @ y0 + T.b
    inside = all(L[i] <= g0[i] <= U[i] for i in range(T.k) if i != T.ref) and \
        all(coef @ y0 + const >= 0 for coef, const in T.extra)
    if inside:
        return value(y0), True
    # LP: min Σ|e| over the box polyhedron (variables ỹ, w ≥ |e|)
    n, k = T.n, T.k
    rows, rhs = [], []
    for i in range(k):
        for d in range(2):
            r1 = np.zeros(n + 2 * k)
            r1[:n] = T.E[i, d]
            r1[n + 2 * i + d] = -1
            rows.append(r1)
            rhs.append(-T.e0[i, d])
            r2 = np.zeros(n + 2 * k)
            r2[:n] = -T.E[i, d]
            r2[n + 2 * i + d] = -1
            rows.append(r2)
            rhs.append(T.e0[i, d])
        if i != T.ref:
            r1 = np.zeros(n + 2 * k)
            r1[:n] = T.a[i]
            rows.append(r1)
            rhs.append(U[i] - T.b[i])
            rows.append(-r1)
            rhs.append(T.b[i] - L[i])
    for coef, const in T.extra:
        r1 = np.zeros(n + 2 * k)
        r1[:n] = -coef
        rows.append(r1)
        rhs.append(const)
    cvec = np.concatenate([np.zeros(n), np.ones(2 * k)])
    res = linprog(cvec, A_ub=np.array(rows), b_ub=np.array(rhs),
                  bounds=[(None, None)] * n + [(0, None)] * (2 * k), method="highs")
    if res.status != 0:
        return None, False
    y = res.x[:n]
    g = T.a @ y + T.b
    # make sure y is strictly feasible for the bound computation (LP tolerance)
    if any(g[i] < L[i] * (1 - 1e-9) or g[i] > U[i] * (1 + 1e-9) for i in range(k) if i != T.ref):
        return None, False
    return value(y) * (1 + 1e-6) + 1e-9, False


def _build(T, L, U, lnum, unum, norm, relaxation):
    """The SOCP of the node (see the module docstring) and its block index map."""
    if relaxation == "secant" and norm != "L2_L2":
        raise ValueError("the secant relaxation is for L2_L2 only")
    k, n = T.k, T.n
    if relaxation == "secant":
        V, _ = _secant_value_bound(T, L, U)
        if V is None:
            V = max(T.UB, 1.0) * 1e3
        ebound = np.sqrt(V) * np.where(np.arange(k) == T.ref, 1.0, U)
    else:
        V = None
        if norm == "L2_L2":
            ebound = np.sqrt(unum * U)
        else:
            ebound = unum.copy()
    ylo, yhi = _unknown_box(T, L, U, ebound)
    if not (np.all(np.isfinite(ylo)) and np.all(np.isfinite(yhi))):
        raise RuntimeError("unbounded unknowns in the node relaxation")

    Bd = _Builder()
    y = Bd.vars("y", n, ylo, yhi)
    blocks = {"y": y, "t": np.full(k, -1), "sp": np.full(k, -1), "rpp": np.full(k, -1),
              "rp": np.full(k, -1), "w": np.full((k, 2), -1)}
    later_soc, later_rsoc = [], []

    # Coefficients that are zero in the program itself are left out (as the C++ node relaxation
    # does): zero at every node, they are no part of the shared pattern.
    def g_expr(i, extra_parts=(), scale=1.0, const_add=0.0):
        nz = T.a[i] != 0
        parts = [(y[nz], T.a[i][nz] * scale)] + list(extra_parts)
        return _aff(*parts, const=T.b[i] * scale + const_add)

    def e_expr(i, d):
        nz = T.E[i, d] != 0
        return _aff((y[nz], T.E[i, d][nz]), const=T.e0[i, d])

    for coef, const in T.extra:
        coef = np.asarray(coef, dtype=float)
        Bd.nonneg(_aff((y[coef != 0], coef[coef != 0]), const=const))

    for i in range(k):
        is_ref = i == T.ref
        if relaxation == "secant":
            hi_t = V
            ti = Bd.var(f"rho{i}" if not is_ref else "tref", 0.0, hi_t, cost=1.0)
            blocks["t"][i] = ti
            if is_ref:
                later_rsoc.append([_aff((ti, 1 / _S2)), _aff(([], []), const=1 / _S2),
                                   e_expr(i, 0), e_expr(i, 1)])
            else:
                Bd.nonneg(g_expr(i, const_add=-L[i]))
                Bd.nonneg(g_expr(i, scale=-1.0, const_add=U[i]))
                s_aff = g_expr(i, scale=(U[i] + L[i]) / _S2, const_add=-U[i] * L[i] / _S2)
                later_rsoc.append([_aff((ti, 1 / _S2)), s_aff, e_expr(i, 0), e_expr(i, 1)])
            continue

        li, ui = lnum[i], unum[i]
        cost_t = 1.0 if (is_ref or relaxation == "envelope") else 1.0 / U[i]
        if relaxation == "envelope" and not is_ref:
            cost_t = 0.0
        ti = Bd.var(f"t{i}", li, ui, cost=cost_t)
        blocks["t"][i] = ti
        # epigraph f_i ≤ t_i
        if norm == "L2_L2":
            if is_ref:
                later_rsoc.append([_aff((ti, 1 / _S2)), _aff(([], []), const=1 / _S2),
                                   e_expr(i, 0), e_expr(i, 1)])
            else:
                later_rsoc.append([_aff((ti, 1 / _S2)), g_expr(i, scale=1 / _S2),
                                   e_expr(i, 0), e_expr(i, 1)])
        elif norm == "L2_L1":
            later_soc.append([_aff((ti, 1.0)), e_expr(i, 0), e_expr(i, 1)])
        else:
            w = [Bd.var(f"w{i}_{d}", 0.0, ui) for d in range(2)]
            blocks["w"][i] = w
            for d in range(2):
                ex = e_expr(i, d)
                Bd.nonneg(_aff((w[d], 1.0), (ex[0], -ex[1]), const=-ex[2]))   # w − e ≥ 0
                Bd.nonneg(_aff((w[d], 1.0), (ex[0], ex[1]), const=ex[2]))     # w + e ≥ 0
            Bd.nonneg(_aff((ti, 1.0), (w[0], -1.0), (w[1], -1.0)))           # t − w₁ − w₂ ≥ 0
        # numerator bounds l ≤ t ≤ u
        Bd.nonneg(_aff((ti, 1.0), const=-li))
        Bd.nonneg(_aff((ti, -1.0), const=ui))
        if is_ref:
            continue
        # denominator bounds
        Bd.nonneg(g_expr(i, const_add=-L[i]))
        Bd.nonneg(g_expr(i, scale=-1.0, const_add=U[i]))
        if relaxation == "linear":
            continue
        # envelope, λ = (u − t)/(u − l)
        du = ui - li
        spi = Bd.var(f"sp{i}", 0.0, U[i])
        rppi = Bd.var(f"rpp{i}", 0.0, ui / L[i], cost=1.0)
        blocks["sp"][i], blocks["rpp"][i] = spi, rppi
        # s' − λL ≥ 0
        Bd.nonneg(_aff((spi, 1.0), (ti, L[i] / du), const=-L[i] * ui / du))
        # λU − s' ≥ 0
        Bd.nonneg(_aff((spi, -1.0), (ti, -U[i] / du), const=U[i] * ui / du))
        # (g − s') − (1−λ)L ≥ 0
        Bd.nonneg(g_expr(i, extra_parts=[(spi, -1.0), (ti, -L[i] / du)], const_add=L[i] * li / du))
        # (1−λ)U − (g − s') ≥ 0
        Bd.nonneg(g_expr(i, extra_parts=[(spi, 1.0), (ti, U[i] / du)], scale=-1.0,
                         const_add=-U[i] * li / du))
        su = math.sqrt(ui)
        later_rsoc.append([_aff((rppi, 1 / _S2)),
                           g_expr(i, extra_parts=[(spi, -1 / _S2)], scale=1 / _S2),
                           _aff((ti, su / du), const=-li * su / du)])
        if li > 0:
            rpi = Bd.var(f"rp{i}", 0.0, li / L[i], cost=1.0)
            blocks["rp"][i] = rpi
            sl = math.sqrt(li)
            later_rsoc.append([_aff((rpi, 1 / _S2)), _aff((spi, 1 / _S2)),
                               _aff((ti, -sl / du), const=sl * ui / du)])

    for blk in later_soc:
        Bd.soc(blk)
    for blk in later_rsoc:
        Bd.rsoc(blk)
    prob = Bd.finish()
    prob["blocks"] = blocks
    prob["var_names"] = Bd.names
    return prob


def _check_args(norm, relaxation, box):
    if norm not in NORMS:
        raise ValueError(f"norm must be one of {NORMS}, got {norm!r}")
    if relaxation not in RELAXATIONS:
        raise ValueError(f"relaxation must be one of {RELAXATIONS}, got {relaxation!r}")
    if relaxation == "secant" and norm != "L2_L2":
        raise ValueError(f"the secant relaxation is for L2_L2 only, got norm {norm!r}")
    if box is not None and box not in BOXES:
        raise ValueError(f"box must be None or one of {BOXES}, got {box!r}")


def _node(T, rng, norm, relaxation, box, numerator_lower, name):
    if box is None:
        box = str(rng.choice(BOXES, p=[0.3, 0.45, 0.25]))
    L, U, B, box = _node_box(T, rng, norm, box)
    UB = max(T.UB, 1e-6)
    unum = UB * U
    unum[T.ref] = UB
    lnum = np.zeros(T.k)
    if numerator_lower:
        vals = T.term_values(norm)       # f_i = term·g = term at the incumbent (g = 1)
        lnum = np.minimum(vals * rng.uniform(0.3, 0.9, size=T.k), 0.5 * unum)
        lnum[T.ref] = 0.0
    p = _build(T, L, U, lnum, unum, norm, relaxation)
    p.update(name=name, shape=T.shape, k=T.k, norm=norm, relaxation=relaxation, box=box,
             ref=T.ref, branch=list(B), L=L, U=U, lnum=lnum, unum=unum, UB_px=T.UB_px,
             gamma_px=T.gamma_px, n_unknowns=T.n, _geom=T)
    return p


def _named_node(what, k, k_min, terms, rng, norm, relaxation, box, numerator_lower):
    """The shared front of triangulation_node / resection_node: checks, name, seed, terms."""
    if k < k_min:
        raise ValueError(f"{what} needs k >= {k_min} {'views' if what == 'triangulation' else 'points'}, got {k}")
    _check_args(norm, relaxation, box)
    name = f"{what}_k{k}_{norm}_{relaxation}"
    if not isinstance(rng, np.random.Generator):
        name += f"_seed{rng}"
        rng = rng_for(rng)
    T = terms(k, rng, norm)
    return _node(T, rng, norm, relaxation, box, numerator_lower, name)


def triangulation_node(k, rng, norm="L2_L2", relaxation="envelope", box=None,
                       numerator_lower=False):
    """Node relaxation of k-view triangulation (3 unknowns); see the module docstring.
    ``rng``: a numpy Generator, an int or a string seed. ``box``: None (random), or one of
    ``BOXES``."""
    return _named_node("triangulation", k, 2, _triangulation_terms, rng, norm, relaxation, box,
                       numerator_lower)


def resection_node(k, rng, norm="L2_L2", relaxation="envelope", box=None, numerator_lower=False):
    """Node relaxation of k-point resection (11 unknowns, X_1 at the origin, H₃₄ = 1)."""
    return _named_node("resection", k, 6, _resection_terms, rng, norm, relaxation, box,
                       numerator_lower)


def rebox(p, L, U, lnum=None, unum=None, name=None):
    """Node ``p`` with denominator intervals [L, U] (arrays over all terms; the reference entry is
    ignored) and numerator bounds (default u_i = UB·U_i, l_i = p's l_i capped at u_i/2): the same
    geometry, relaxation and sparsity pattern, new numbers."""
    T = p["_geom"]
    L = np.array(L, dtype=float)
    U = np.array(U, dtype=float)
    nonref = [j for j in range(T.k) if j != T.ref]
    L[nonref] = np.maximum(L[nonref], _L_FLOOR)
    U[nonref] = np.maximum(U[nonref], L[nonref] * (1 + 1e-3))
    L[T.ref] = U[T.ref] = 1.0
    UB = max(T.UB, 1e-6)
    if unum is None:
        unum = UB * U
        unum[T.ref] = UB
    if lnum is None:
        lnum = np.minimum(p["lnum"], 0.5 * unum)
    c = _build(T, L, U, np.asarray(lnum, float), np.asarray(unum, float), p["norm"], p["relaxation"])
    meta = {kk: v for kk, v in p.items() if kk not in c}
    c.update(meta)
    c.update(L=L, U=U, lnum=np.asarray(lnum, float), unum=np.asarray(unum, float),
             name=name or p["name"] + "_rebox")
    if c["G"].nnz != p["G"].nnz or not (np.array_equal(c["G"].indices, p["G"].indices)
                                        and np.array_equal(c["G"].indptr, p["G"].indptr)):
        raise RuntimeError("the new box changed the sparsity pattern")
    return c


def solve_child_on_parent(parent, child, warm):
    """Solve ``child`` on a conic.Solver set up and solved for ``parent`` (the B&B's path: same
    shape, numbers pushed with update_c / update_h / update_g_values / update_bounds), with or
    without warm start. Returns the child's result dict."""
    from globalopt import conic
    args, kw = conic_args(parent)
    solver = conic.Solver(*args, **kw)
    solver.solve()
    solver.update_c(child["c"])
    solver.update_h(child["h"])
    solver.update_g_values(child["G"].data)
    solver.update_bounds(child["xlo"], child["xhi"])
    solver.set_settings(warm_start=warm)
    return solver.solve()


def child_node(p, upper=None, rng=None):
    """A child of node ``p``: its widest (relative width) branching interval bisected, the other
    denominators re-propagated, u_i = UB·U_i recomputed; the same sparsity pattern as ``p``.
    ``upper``: keep the upper half (True), the lower (False) or pick at random (None)."""
    T = p["_geom"]
    L, U = p["L"].copy(), p["U"].copy()
    B = p["branch"] or [i for i in range(T.k) if i != T.ref]
    rel = [(U[i] - L[i]) / U[i] for i in B]
    i = B[int(np.argmax(rel))]
    mid = 0.5 * (L[i] + U[i])
    if upper is None:
        upper = bool((rng or np.random.default_rng(0)).random() < 0.5)
    if upper:
        L[i] = mid
    else:
        U[i] = mid
    L, U = _propagate(T, p["branch"], L, U)
    return rebox(p, L, U, name=p["name"] + ("_up" if upper else "_lo"))


def true_cost(p, y, tol=1e-7):
    """The node's fractional cost Σ_i ratio_i at unknowns ỹ (in the SOCP's units: the incumbent
    ỹ = 0 costs UB, = 1 unless γ was floored), and whether ỹ lies in the node up to ``tol``
    (relative): L ≤ g ≤ U, every numerator f_i = ratio_i·g_i ≤ u_i, the chart row ≥ 0."""
    T = p["_geom"]
    y = np.asarray(y, float)
    vals = T.term_values(p["norm"], y)
    g = T.a @ y + T.b
    f = vals * g
    inside = bool(np.all(g >= p["L"] * (1 - tol)) and np.all(g <= p["U"] * (1 + tol))
                  and np.all(f <= p["unum"] * (1 + tol) + tol)
                  and all(coef @ y + const >= -tol for coef, const in T.extra))
    return float(np.sum(vals)), inside


# ----------------------------------------------------------------------------------------------
# Generic random SOCPs
# ----------------------------------------------------------------------------------------------

def _rsoc_map(v):
    """The orthogonal involution (u, v, w) ↦ ((u+v)/√2, (u−v)/√2, w): RSOC ↔ SOC."""
    out = np.array(v, dtype=float)
    out[0] = (v[0] + v[1]) / _S2
    out[1] = (v[0] - v[1]) / _S2
    return out


def _soc_pair(m, kind, rng):
    """(s, z) in SOC(m) with sᵀz = 0: kind 'int_zero', 'zero_int', 'boundary'."""
    if m == 1:
        if kind == "boundary":
            kind = "int_zero" if rng.random() < 0.5 else "zero_int"
    if kind == "boundary":
        v = rng.normal(size=m - 1)
        v /= np.linalg.norm(v)
        s = rng.uniform(0.3, 3) * np.concatenate([[1.0], v])
        z = rng.uniform(0.3, 3) * np.concatenate([[1.0], -v])
        return s, z
    x = rng.normal(size=m - 1)
    inner = np.concatenate([[np.linalg.norm(x) + rng.uniform(0.3, 2.0)], x])
    if kind == "int_zero":
        return inner, np.zeros(m)
    return np.zeros(m), inner


def _random_interior(m, kind_cone, rng):
    if kind_cone == "nonneg":
        return rng.uniform(0.3, 3, size=m)
    x = rng.normal(size=m - 1)
    v = np.concatenate([[np.linalg.norm(x) + rng.uniform(0.3, 2.0)], x])
    return _rsoc_map(v) if kind_cone == "rsoc" else v


def random_socp(rng, feasible=True, n=None):
    """A random SOCP/LP of mixed cones (orthant, SOC incl. size 1, rotated) built from a known
    primal–dual pair. ``feasible``: True (optimal, with finite variable bounds that contain an
    optimal point; sometimes as explicit box rows of G), "primal_infeasible" (Farkas certificate
    (y, z) built in; finite bounds) or "dual_infeasible" (primal feasible with an improving ray;
    no bounds). Metadata: 'expected' (the status), 'x0', 'y0', 'z0', 'opt' (optimal value, when
    feasible)."""
    name = "random_socp"
    if not isinstance(rng, np.random.Generator):
        name += f"_seed{rng}"
        rng = rng_for(rng)
    mode = {True: "optimal", "optimal": "optimal", "primal_infeasible": "primal_infeasible",
            "dual_infeasible": "dual_infeasible"}.get(feasible)
    if mode is None:
        raise ValueError(f"feasible must be True, 'primal_infeasible' or 'dual_infeasible', got {feasible!r}")
    n = int(n or rng.integers(2, 21))
    lp_only = rng.random() < 0.15
    l = int(rng.integers(0, 10)) if not lp_only else int(rng.integers(n, 2 * n + 3))
    q, r = [], []
    if not lp_only:
        for _ in range(int(rng.integers(0, 4))):
            q.append(int(rng.choice([1, 2, 3, 4, 5, 8])))
        for _ in range(int(rng.integers(0, 4))):
            r.append(int(rng.choice([3, 3, 4, 5, 6])))
        if not q and not r:
            r.append(3)
    box_rows = mode == "optimal" and rng.random() < 0.3
    p = int(rng.integers(0, max(1, n // 2)))
    # [A; G] of full column rank (no lineality space): enough cone rows
    l = max(l, n + 1 - p - sum(q) - sum(r))
    m_cone = l + sum(q) + sum(r)
    density = rng.uniform(0.25, 0.8)

    def rand_sparse(rows, cols):
        M = sp.random(rows, cols, density=density, random_state=rng, data_rvs=rng.standard_normal)
        M = M.toarray()
        # every column and every row gets something
        for j in range(cols):
            if rows and not M[:, j].any():
                M[rng.integers(rows), j] = rng.standard_normal()
        for i in range(rows):
            if cols and not M[i].any():
                M[i, rng.integers(cols)] = rng.standard_normal()
        return M

    G = rand_sparse(m_cone, n)
    A = rand_sparse(p, n) if p else np.zeros((0, n))
    blocks = [("nonneg", 1)] * l + [("soc", m) for m in q] + [("rsoc", m) for m in r]
    x0 = rng.normal(size=n)
    meta = dict(expected={"optimal": "OPTIMAL", "primal_infeasible": "PRIMAL_INFEASIBLE",
                          "dual_infeasible": "DUAL_INFEASIBLE"}[mode])

    if mode == "optimal":
        s0, z0 = [], []
        for kind, m in blocks:
            kd = rng.choice(["int_zero", "zero_int", "boundary"], p=[0.35, 0.35, 0.3])
            s, z = _soc_pair(m, kd, rng)
            if kind == "rsoc":
                s, z = _rsoc_map(s), _rsoc_map(z)
            s0.append(s)
            z0.append(z)
        s0 = np.concatenate(s0)
        z0 = np.concatenate(z0)
        y0 = rng.normal(size=p)
        h = G @ x0 + s0
        b = A @ x0
        c = -(A.T @ y0) - G.T @ z0
        R = rng.uniform(1, 10) * (1 + np.abs(x0))
        xlo, xhi = x0 - R, x0 + R
        if box_rows:
            # explicit box rows (singleton orthant rows) x_j ≥ lo_j, x_j ≤ hi_j: inactive at x0
            js = rng.choice(n, size=min(n, int(rng.integers(1, n + 1))), replace=False)
            add_G, add_h = [], []
            for j in js:
                e = np.zeros(n)
                e[j] = -1.0
                add_G.append(e)
                add_h.append(-xlo[j])
                add_G.append(-e)
                add_h.append(xhi[j])
            G = np.vstack([np.array(add_G), G])
            h = np.concatenate([add_h, h])
            s0 = np.concatenate([np.array(add_h) - np.array(add_G) @ x0, s0])
            z0 = np.concatenate([np.zeros(len(add_h)), z0])
            l += len(add_h)
            if rng.random() < 0.5:
                xlo = xhi = None                 # bounds only from the box rows … of some vars
                if len(js) < n:
                    xlo, xhi = x0 - R, x0 + R
        meta.update(x0=x0, y0=y0, z0=z0, opt=float(c @ x0))
    elif mode == "primal_infeasible":
        z0 = np.concatenate([_random_interior(m, kind, rng) for kind, m in blocks])
        y0 = rng.normal(size=p)
        if p:
            # make Aᵀy0 = −Gᵀz0 by a rank-one change of A
            resid = -(G.T @ z0) - A.T @ y0
            A = A + np.outer(y0, resid) / (y0 @ y0)
        else:
            G = G - np.outer(z0, z0 @ G) / (z0 @ z0)
        h = rng.normal(size=m_cone)
        b = rng.normal(size=p)
        val = b @ y0 + h @ z0
        target = -rng.uniform(0.5, 2.0)
        h = h + z0 * (target - val) / (z0 @ z0)
        # a strictly feasible dual point (y1, z1), so the problem is not also dual infeasible
        z1 = np.concatenate([_random_interior(m, kind, rng) for kind, m in blocks])
        c = -(A.T @ rng.normal(size=p)) - G.T @ z1
        R = rng.uniform(1, 10)
        xlo, xhi = np.full(n, -R), np.full(n, R)
        meta.update(y0=y0, z0=z0)
    else:  # dual infeasible: a ray d with cᵀd < 0, A d = 0, −G d ∈ K, and a feasible x0
        d = rng.normal(size=n)
        ds = np.concatenate([_random_interior(m, kind, rng) for kind, m in blocks])
        G = G + np.outer(-ds - G @ d, d) / (d @ d)
        if p:
            A = A - np.outer(A @ d, d) / (d @ d)
        s0 = np.concatenate([_random_interior(m, kind, rng) for kind, m in blocks])
        h = G @ x0 + s0
        b = A @ x0
        c = rng.normal(size=n)
        c = c - (c @ d + rng.uniform(0.5, 2.0)) * d / (d @ d)
        xlo = xhi = None
        meta.update(x0=x0, ray=d)

    Gs = sp.csc_matrix(G)
    Gs.sort_indices()
    As = sp.csc_matrix(A)
    As.sort_indices()
    prob = dict(c=np.asarray(c, float), A=As, b=np.asarray(b, float), G=Gs, h=np.asarray(h, float),
                l=int(l), q=q, r=r, xlo=xlo, xhi=xhi, name=name, shape="random", mode=mode)
    prob.update(meta)
    return prob


# ----------------------------------------------------------------------------------------------
# Interop: our solver's arguments, the SOC form, Clarabel, QOCO, CBF
# ----------------------------------------------------------------------------------------------

def conic_args(p):
    """(args, kwargs) for globalopt.conic.solve / Solver."""
    return ((p["c"], p["A"], p["b"], p["G"], p["h"], p["l"], tuple(p["q"]), tuple(p["r"])),
            dict(xlo=p.get("xlo"), xhi=p.get("xhi")))


def soc_form(p):
    """The problem with rotated cones mapped to SOC (exact): dict(G, h, l, q) with q the SOC
    sizes in order (the former rotated cones last); A, b, c unchanged."""
    G = sp.csr_matrix(p["G"])
    h = np.array(p["h"], dtype=float)
    start = p["l"] + sum(p["q"])
    rows = []
    for m in p["r"]:
        rows.append((start, start + 1))
        start += m
    if rows:
        T = sp.lil_matrix((G.shape[0], G.shape[0]))
        T.setdiag(1.0)
        for i, j in rows:
            T[i, i], T[i, j] = 1 / _S2, 1 / _S2
            T[j, i], T[j, j] = 1 / _S2, -1 / _S2
        T = T.tocsr()
        G = T @ G
        h = T @ h
    return dict(G=sp.csc_matrix(G), h=h, l=p["l"], q=list(p["q"]) + list(p["r"]))


_CLARABEL_STATUS = {"Solved": "OPTIMAL", "PrimalInfeasible": "PRIMAL_INFEASIBLE",
                    "DualInfeasible": "DUAL_INFEASIBLE", "MaxIterations": "MAX_ITERATIONS",
                    "MaxTime": "TIME_LIMIT", "NumericalError": "NUMERICAL_ERROR",
                    "InsufficientProgress": "NUMERICAL_ERROR", "AlmostSolved": "ALMOST_OPTIMAL",
                    "AlmostPrimalInfeasible": "ALMOST_PRIMAL_INFEASIBLE",
                    "AlmostDualInfeasible": "ALMOST_DUAL_INFEASIBLE"}


def solve_clarabel(p, **settings):
    """Solve with Clarabel (rotated cones mapped to SOC, SOC(1) as an orthant row). Returns
    dict(status (our names), obj, dual_obj, x, iterations, time (Clarabel's own solve_time,
    setup included), raw_status)."""
    import clarabel
    f = soc_form(p)
    n = p["c"].size
    Aeq = sp.csc_matrix(p["A"]) if p["A"] is not None else sp.csc_matrix((0, n))
    Ac = sp.vstack([Aeq, f["G"]]).tocsc()
    bc = np.concatenate([np.asarray(p["b"], float), f["h"]])
    cones = []
    if Aeq.shape[0]:
        cones.append(clarabel.ZeroConeT(Aeq.shape[0]))
    nonneg = f["l"]
    for m in f["q"]:
        if m == 1:
            nonneg += 1
            continue
        if nonneg:
            cones.append(clarabel.NonnegativeConeT(nonneg))
            nonneg = 0
        cones.append(clarabel.SecondOrderConeT(m))
    if nonneg:
        cones.append(clarabel.NonnegativeConeT(nonneg))
    st = clarabel.DefaultSettings()
    st.verbose = False
    for key, val in settings.items():
        setattr(st, key, val)
    solver = clarabel.DefaultSolver(sp.csc_matrix((n, n)), np.asarray(p["c"], float), Ac, bc,
                                    cones, st)
    sol = solver.solve()
    raw = str(sol.status)
    return dict(status=_CLARABEL_STATUS.get(raw, raw), raw_status=raw, obj=float(sol.obj_val),
                dual_obj=float(sol.obj_val_dual), x=np.array(sol.x), iterations=int(sol.iterations),
                time=float(sol.solve_time))


_QOCO_STATUS = {"QOCO_SOLVED": "OPTIMAL", "QOCO_SOLVED_INACCURATE": "ALMOST_OPTIMAL",
                "QOCO_NUMERICAL_ERROR": "NUMERICAL_ERROR", "QOCO_MAX_ITER": "MAX_ITERATIONS",
                "QOCO_UNSOLVED": "UNSOLVED"}


def solve_qoco(p, **settings):
    """Solve with QOCO (rotated cones mapped to SOC; SOC(1) must not occur before an orthant row
    of larger index, which holds for the node shapes). Returns dict(status, obj, x, iterations,
    time (QOCO's setup_time_sec + solve_time_sec), raw_status)."""
    import qoco
    f = soc_form(p)
    if any(m == 1 for m in f["q"]):
        raise ValueError("QOCO path: SOC of size 1 not supported")
    n = p["c"].size
    pe = p["b"].size
    solver = qoco.QOCO()
    solver.setup(n, f["G"].shape[0], pe, None, np.asarray(p["c"], float),
                 sp.csc_matrix(p["A"]) if pe else None, np.asarray(p["b"], float) if pe else None,
                 f["G"], f["h"], f["l"], len(f["q"]), np.array(f["q"], dtype=np.int32),
                 verbose=0, **settings)
    res = solver.solve()
    return dict(status=_QOCO_STATUS.get(res.status, res.status), raw_status=res.status,
                obj=float(res.obj), x=np.array(res.x), iterations=int(res.iters),
                time=float(res.setup_time_sec) + float(res.solve_time_sec),
                setup_time=float(res.setup_time_sec), solve_time=float(res.solve_time_sec))


def parse_cbf(path):
    """Independent reader for the CBF subset our writer emits (and a bit more): VAR with F / L+ /
    L- / L= / Q / QR cones, CON with the same, OBJSENSE MIN, OBJACOORD, OBJBCOORD (must be 0),
    ACOORD, BCOORD, and our '#@XBOUNDS' comments. Returns a problem dict."""
    raw = [ln.strip() for ln in open(path)]
    bounds = {}
    lines = []
    i = 0
    while i < len(raw):
        ln = raw[i]
        if ln.startswith("#@XBOUNDS"):
            cnt = int(ln.split()[1])
            for j in range(cnt):
                parts = raw[i + 1 + j][2:].split()
                bounds[int(parts[0])] = (float(parts[1]), float(parts[2]))
            i += cnt + 1
            continue
        if ln and not ln.startswith("#"):
            lines.append(ln)
        i += 1
    it = iter(lines)
    n = m = 0
    var_cones, con_cones = [], []
    c = None
    acoord, bcoord = [], []
    for kw in it:
        if kw == "VER":
            next(it)
        elif kw == "OBJSENSE":
            if next(it) != "MIN":
                raise ValueError("only OBJSENSE MIN")
        elif kw in ("VAR", "CON"):
            tot, cnt = map(int, next(it).split())
            cones = []
            for _ in range(cnt):
                nm, dim = next(it).split()
                cones.append((nm, int(dim)))
            if kw == "VAR":
                n, var_cones = tot, cones
                c = np.zeros(n)
            else:
                m, con_cones = tot, cones
        elif kw == "OBJACOORD":
            for _ in range(int(next(it))):
                j, v = next(it).split()
                c[int(j)] = float(v)
        elif kw == "OBJBCOORD":
            if float(next(it)) != 0.0:
                raise ValueError("objective constant not supported")
        elif kw == "ACOORD":
            for _ in range(int(next(it))):
                a, j, v = next(it).split()
                acoord.append((int(a), int(j), float(v)))
        elif kw == "BCOORD":
            for _ in range(int(next(it))):
                a, v = next(it).split()
                bcoord.append((int(a), float(v)))
        else:
            raise ValueError(f"unsupported CBF keyword {kw}")
    Acon = sp.coo_matrix(([v for _, _, v in acoord], ([a for a, _, _ in acoord],
                                                       [j for _, j, _ in acoord])), shape=(m, n)).tocsr()
    bcon = np.zeros(m)
    for a, v in bcoord:
        bcon[a] += v
    # collect (row expression: Acon row or variable) per cone kind; expression = (sparse row, const)
    groups = {"L=": [], "L+": [], "Q": [], "QR": []}
    start = 0
    for nm, dim in con_cones:
        rows = [(Acon[start + t], bcon[start + t]) for t in range(dim)]
        if nm == "L-":
            rows = [(-rw, -cst) for rw, cst in rows]
            nm = "L+"
        if nm == "F":
            pass
        elif nm in ("L=", "L+"):
            groups[nm].extend(rows)
        else:
            groups[nm].append(rows)
        start += dim
    start = 0
    for nm, dim in var_cones:
        rows = []
        for t in range(dim):
            e = sp.csr_matrix(([1.0], ([0], [start + t])), shape=(1, n))
            rows.append((e, 0.0))
        if nm == "L-":
            rows = [(-rw, -cst) for rw, cst in rows]
            nm = "L+"
        if nm in ("L=", "L+"):
            groups[nm].extend(rows)
        elif nm in ("Q", "QR"):
            groups[nm].append(rows)
        start += dim
    # A x − b ∈ L=  →  A x = −const ; s = a x + const ∈ K  →  G = −a, h = const
    eq = groups["L="]
    A = sp.vstack([rw for rw, _ in eq]).tocsc() if eq else sp.csc_matrix((0, n))
    b = -np.array([cst for _, cst in eq]) if eq else np.zeros(0)
    cone_rows = list(groups["L+"])
    q = []
    for blk in groups["Q"]:
        cone_rows.extend(blk)
        q.append(len(blk))
    r = []
    for blk in groups["QR"]:
        cone_rows.extend(blk)
        r.append(len(blk))
    G = (-sp.vstack([rw for rw, _ in cone_rows])).tocsc() if cone_rows else sp.csc_matrix((0, n))
    h = np.array([cst for _, cst in cone_rows])
    xlo = xhi = None
    if bounds:
        xlo, xhi = np.full(n, -np.inf), np.full(n, np.inf)
        for j, (lo, hi) in bounds.items():
            xlo[j], xhi[j] = lo, hi
    G.sort_indices()
    A.sort_indices()
    return dict(c=c, A=A, b=b, G=G, h=h, l=len(groups["L+"]), q=q, r=r, xlo=xlo, xhi=xhi)


__all__ = ["NORMS", "RELAXATIONS", "BOXES", "TRIANGULATION_K", "RESECTION_K", "rng_for",
           "triangulation_node", "resection_node", "rebox", "child_node", "true_cost",
           "random_socp", "conic_args",
           "soc_form", "solve_clarabel", "solve_qoco", "parse_cbf"]
