"""Multi-start local search for one point seen in N ≥ 2 views, under any of the three norms,
constrained to points in front of every camera. Independent of globalopt (numpy + scipy).

Parametrisation: a projective chart of the first view v₀ (P₀ = [M | p]): for (a, b, ρ),

    X(a, b, ρ) = (ρ C₀ + M⁻¹ (a, b, 1)ᵀ, ρ),  C₀ = −M⁻¹ p,

so P₀ X = (a, b, 1): view v₀ sees (a, b) at depth sign ρ. ρ ≥ 0 covers every point in front of v₀,
*including the points at infinity* (ρ = 0), which a Euclidean parametrisation cannot reach. A point
is feasible when ρ ≥ 0 and P_v₃·X > 0 for every view (for ρ > 0 that is (P₃·X)·X₄ > 0; at ρ = 0
it is the limit of feasible points). ρ is measured in units of the DLT point's, so it is O(1).

Starts (≥ n_starts, default 60): the DLT point; the most interior point of the cheirality cone (an
LP) and points between it and the DLT point; for every view (at most 12), points along its ray
through its observation at depths spread log-uniformly over [1/30, 30]× the DLT depth; the ray's
point at infinity; random perturbations of the DLT point (±20 px, depth × e^N(0,1)) up to the count. Each start is refined by

- L2_L2: scipy.optimize.least_squares (trf, ρ ≥ 0 as a bound), kept only if the end point is
  feasible; and, for every norm,
- a vectorised Nelder–Mead over all starts at once with infeasible points costing +inf, whose best
  few end points are polished by scipy's Nelder–Mead (restarted) under the exact cost.

Whatever the search does, what it returns is honest: the true cost of a feasible point.
"""

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares, minimize

from .geometry import dlt, most_interior_point, term_cost


@dataclass
class Result:
    cost: float  # best cost found (true cost at a feasible point); inf if none
    X: np.ndarray  # homogeneous 4-vector of that point (X₄ ≥ 0), None if none
    minima: list = field(default_factory=list)  # distinct feasible local minima (cost, X)
    n_starts: int = 0
    n_feasible: int = 0


class Chart:
    """The (a, b, ρ) chart of the first view and the vectorised cost of one point."""

    def __init__(self, Ps, obs, norm):
        self.P = np.array([np.asarray(P, dtype=np.float64) for P in Ps])  # (k, 3, 4)
        self.obs = np.array([np.asarray(o, dtype=np.float64).ravel() for o in obs])  # (k, 2)
        self.norm = norm
        M, p = self.P[0, :, :3], self.P[0, :, 3]
        self.Minv = np.linalg.inv(M)
        self.C = -self.Minv @ p
        self.rho0 = 1.0
        Xd = dlt(self.P, self.obs)
        z = self.to_chart(Xd)
        if z is not None and z[2] > 0:
            self.rho0 = z[2]
            self.z_dlt = np.array([z[0], z[1], 1.0])
        else:
            self.z_dlt = None

    def homog(self, Z):
        """Z (S, 3) → X (S, 4)."""
        Z = np.atleast_2d(Z)
        rho = Z[:, 2] * self.rho0
        ab1 = np.column_stack([Z[:, 0], Z[:, 1], np.ones(len(Z))])
        return np.column_stack([rho[:, None] * self.C + ab1 @ self.Minv.T, rho])

    @property
    def A(self):
        """(3k, 4) matrix with Y = A (a, b, 1, ρ) stacked over views: X is affine in (a, b, ρ)."""
        if not hasattr(self, "_A"):
            B = np.zeros((4, 4))
            B[:3, :3] = self.Minv
            B[:3, 3] = self.rho0 * self.C
            B[3, 3] = self.rho0
            self._A = (self.P.reshape(-1, 4) @ B)
        return self._A

    def to_chart(self, X):
        """Homogeneous X → (a, b, ρ/ρ₀), or None if X is on v₀'s principal plane."""
        X = np.asarray(X, dtype=np.float64)
        y = self.P[0] @ X
        if abs(y[2]) < 1e-14 * np.linalg.norm(X) * np.linalg.norm(self.P[0]):
            return None
        X = X / y[2]
        return np.array([y[0] / y[2], y[1] / y[2], X[3] / self.rho0])

    def project(self, Z):
        Z = np.atleast_2d(Z)
        aug = np.column_stack([Z[:, 0], Z[:, 1], np.ones(len(Z)), Z[:, 2]])
        return (aug @ self.A.T).reshape(len(Z), -1, 3)  # (S, k, 3)

    def feasible(self, Z):
        Z = np.atleast_2d(Z)
        Y = self.project(Z)
        return (Z[:, 2] >= 0) & np.all(Y[:, :, 2] > 0, axis=1)

    def costs(self, Z, idx=None):
        """True cost per row of Z; +inf where infeasible (idx: ignored, one point)."""
        Z = np.atleast_2d(Z)
        Y = self.project(Z)
        with np.errstate(all="ignore"):
            du = Y[:, :, 0] / Y[:, :, 2] - self.obs[:, 0]
            dv = Y[:, :, 1] / Y[:, :, 2] - self.obs[:, 1]
            t = term_cost((du, dv), self.norm)
            c = t.sum(axis=1)
        ok = (Z[:, 2] >= 0) & np.all(Y[:, :, 2] > 0, axis=1) & np.isfinite(c)
        return np.where(ok, c, np.inf)

    def residual_vector(self, z):
        Y = self.project(z[None])[0]
        with np.errstate(all="ignore"):
            r = Y[:, :2] / Y[:, 2:3] - self.obs
        r = r.ravel()
        return np.where(np.isfinite(r), r, 1e12)

    def residual_jacobian(self, z):
        """d residual_vector / d(a, b, ρ), analytic: Y = A (a, b, 1, ρ), r = Y₁,₂ / Y₃ − obs."""
        Ak = self.A.reshape(-1, 3, 4)[:, :, [0, 1, 3]]  # (k, 3, 3): columns for a, b, ρ
        Y = self.project(z[None])[0]
        with np.errstate(all="ignore"):
            inv = 1.0 / Y[:, 2]
            J = (Ak[:, :2, :] - (Y[:, :2] * inv[:, None])[:, :, None] * Ak[:, 2:3, :]) * inv[:, None, None]
        J = J.reshape(-1, 3)
        return np.where(np.isfinite(J), J, 0.0)


def _starts(chart, rng, n_starts):
    P, obs = chart.P, chart.obs
    starts = []
    if chart.z_dlt is not None:
        starts.append(chart.z_dlt)
    # Depth scale of the DLT point in each view (fallback: distance between camera centres).
    Xd = chart.homog(chart.z_dlt)[0] if chart.z_dlt is not None else None
    # Rays of up to 12 views, fewer depths per ray when there are many views (≈ 60–80 starts).
    views = np.arange(len(P)) if len(P) <= 12 else np.sort(rng.choice(len(P), 12, replace=False))
    n_depths = 9 if len(views) <= 5 else 4
    for k in views:
        Mk, pk = P[k][:, :3], P[k][:, 3]
        Ck = -np.linalg.solve(Mk, pk)
        dk = np.linalg.solve(Mk, np.array([obs[k, 0], obs[k, 1], 1.0]))  # P_k (C_k + λ d_k) = λ (u, v, 1)
        if Xd is not None and abs(Xd[3]) > 0:
            lam0 = abs(P[k][2] @ Xd / Xd[3])
        else:
            lam0 = np.linalg.norm(Ck - chart.C) / max(np.linalg.norm(dk), 1e-300)
        lam0 = max(lam0, 1e-6)
        for lam in lam0 * np.exp(np.linspace(np.log(1 / 30), np.log(30), n_depths)):
            z = chart.to_chart(np.append(Ck + lam * dk, 1.0))
            if z is not None and z[2] >= 0:
                starts.append(z)
        z = chart.to_chart(np.append(dk, 0.0))  # the ray's point at infinity
        if z is not None:
            starts.append(np.array([z[0], z[1], 0.0]))
            starts.append(np.array([z[0], z[1], 1e-3]))
    # The most interior point of the cheirality cone (an LP) and points between it and the DLT
    # point: when every other start is behind some camera, these are not.
    Xi = most_interior_point(P)
    if Xi is not None:
        zi = chart.to_chart(Xi)
        if zi is not None and zi[2] >= 0:
            starts.append(zi)
            if Xd is not None:
                Xdn = Xd / np.linalg.norm(Xd) * np.sign(Xd[3] if Xd[3] != 0 else 1.0)
                for w in (0.25, 0.5, 0.75, 0.9):
                    z = chart.to_chart(w * Xdn + (1 - w) * Xi / np.linalg.norm(Xi))
                    if z is not None and z[2] >= 0:
                        starts.append(z)
    base = chart.z_dlt if chart.z_dlt is not None else np.array([obs[0, 0], obs[0, 1], 1.0])
    while len(starts) < n_starts:
        z = base + np.array([rng.normal(scale=20), rng.normal(scale=20), 0.0])
        z[2] = base[2] * np.exp(rng.normal(scale=1.0))
        starts.append(z)
    return np.array(starts)


def _nelder_mead_batch(chart, Z0, iters=400, step=None):
    """Nelder–Mead on every row of Z0 at once (standard coefficients 1, 2, ½, ½). chart.costs(Z, idx)
    is the cost of row Z[i] of problem idx[i] (for one point, every row is the same problem).
    Returns (S, 3)."""
    S, n = Z0.shape
    if step is None:
        step = np.column_stack([np.full(S, 3.0), np.full(S, 3.0), np.maximum(0.25 * Z0[:, 2], 0.05)])
    simplex = np.repeat(Z0[:, None, :], n + 1, axis=1)
    for j in range(n):
        simplex[:, j + 1, j] += step[:, j]
    rows = np.arange(S)
    rows_v = np.repeat(rows, n + 1)
    f = chart.costs(simplex.reshape(-1, n), rows_v).reshape(S, n + 1)
    for it in range(iters):
        if it % 20 == 0:
            spread = f.max(axis=1) - f.min(axis=1)
            size = np.abs(simplex - simplex[:, :1]).max(axis=(1, 2))
            if np.all(np.isfinite(f[:, 0]) & (spread <= 1e-13 * (1 + f[:, 0])) & (size < 1e-9)):
                break
        order = np.argsort(f, axis=1)
        simplex = np.take_along_axis(simplex, order[:, :, None], axis=1)
        f = np.take_along_axis(f, order, axis=1)
        centroid = simplex[:, :n].mean(axis=1)
        worst = simplex[:, n]
        xr = centroid + (centroid - worst)
        fr = chart.costs(xr, rows)
        xe = centroid + 2 * (centroid - worst)
        fe = chart.costs(xe, rows)
        xc_out = centroid + 0.5 * (xr - centroid)
        xc_in = centroid + 0.5 * (worst - centroid)
        fco = chart.costs(xc_out, rows)
        fci = chart.costs(xc_in, rows)
        new_x = worst.copy()
        new_f = f[:, n].copy()
        exp_ok = (fr < f[:, 0]) & (fe < fr)
        refl_ok = ~exp_ok & (fr < f[:, n - 1])  # includes fr < f₀ with a failed expansion
        rest = ~exp_ok & ~refl_ok
        outc = rest & (fr < f[:, n]) & (fco <= fr)
        inc = rest & (fr >= f[:, n]) & (fci < f[:, n])
        shrink = rest & ~outc & ~inc
        new_x[exp_ok], new_f[exp_ok] = xe[exp_ok], fe[exp_ok]
        new_x[refl_ok], new_f[refl_ok] = xr[refl_ok], fr[refl_ok]
        new_x[outc], new_f[outc] = xc_out[outc], fco[outc]
        new_x[inc], new_f[inc] = xc_in[inc], fci[inc]
        simplex[:, n] = new_x
        f[:, n] = new_f
        if shrink.any():
            best = simplex[shrink, :1]
            simplex[shrink, 1:] = best + 0.5 * (simplex[shrink, 1:] - best)
            f[shrink, 1:] = chart.costs(simplex[shrink, 1:].reshape(-1, n),
                                        np.repeat(rows[shrink], n)).reshape(-1, n)
    k = np.argmin(f, axis=1)
    return simplex[rows, k]


def _polish_nm(chart, z, restarts=2):
    A = chart.A.reshape(-1, 3, 4)
    A0, A1, A2, A3 = A[:, :, 0], A[:, :, 1], A[:, :, 2], A[:, :, 3]
    ou, ov = chart.obs[:, 0], chart.obs[:, 1]
    l1 = chart.norm == "L1_L1"

    def fun(v):  # the same cost as chart.costs, for one point, without the batch overhead
        if v[2] < 0:
            return np.inf
        Y = A0 * v[0] + A1 * v[1] + A2 + A3 * v[2]
        if np.any(Y[:, 2] <= 0):
            return np.inf
        du, dv = Y[:, 0] / Y[:, 2] - ou, Y[:, 1] / Y[:, 2] - ov
        return float(np.sum(np.abs(du) + np.abs(dv)) if l1 else np.sum(np.sqrt(du * du + dv * dv)))

    best_z, best_f = z, fun(z)
    for _ in range(restarts):
        res = minimize(fun, best_z, method="Nelder-Mead",
                       options={"xatol": 1e-8, "fatol": 1e-12 * max(best_f, 1e-9), "maxiter": 1000})
        res.fun = float(chart.costs(res.x[None])[0])  # the batch evaluation is the reference
        if res.fun < best_f:
            best_z, best_f = res.x, res.fun
        else:
            break
    return best_z, best_f


def multistart(Ps, obs, norm="L2_L2", n_starts=60, seed=0, polish_best=2):
    """Best feasible local minimum of the point seen as obs[k] = (u, v) by Ps[k], from ≥ n_starts
    starts. See the module docstring."""
    chart = Chart(Ps, obs, norm)
    rng = np.random.default_rng(seed)
    Z0 = _starts(chart, rng, n_starts)
    ends = []
    if norm == "L2_L2":
        for z0 in Z0:
            if not np.all(np.isfinite(chart.residual_vector(z0))):
                continue
            try:
                # ρ = q² keeps ρ ≥ 0 without bounds, so MINPACK's LM can be used.
                q0 = np.array([z0[0], z0[1], np.sqrt(max(z0[2], 0.0))])
                sq = lambda q: np.array([q[0], q[1], q[2] * q[2]])
                fun = lambda q: chart.residual_vector(sq(q))
                jac = lambda q: chart.residual_jacobian(sq(q)) * np.array([1.0, 1.0, 2 * q[2]])
                res = least_squares(fun, q0, jac=jac, method="lm", x_scale="jac",
                                    xtol=1e-13, ftol=1e-13, gtol=1e-13, max_nfev=300)
                ends.append(sq(res.x))
            except ValueError:
                continue
    feasible0 = np.isfinite(chart.costs(Z0))
    if feasible0.any():
        Znm = _nelder_mead_batch(chart, Z0[feasible0])
        ends.extend(list(Znm))
    ends = np.array(ends) if ends else np.zeros((0, 3))
    f = chart.costs(ends) if len(ends) else np.zeros(0)
    minima = []
    order = np.argsort(f)
    for i in order[:polish_best]:
        if not np.isfinite(f[i]):
            break
        z, fz = _polish_nm(chart, ends[i]) if norm != "L2_L2" else (ends[i], f[i])
        minima.append((fz, z))
    for i in order[polish_best:]:
        if np.isfinite(f[i]):
            minima.append((f[i], ends[i]))
    if not minima:
        return Result(np.inf, None, [], len(Z0), 0)
    minima.sort(key=lambda m: m[0])
    distinct = []
    for fz, z in minima:
        X = chart.homog(z)[0]
        Xn = X / np.linalg.norm(X)
        if all(np.linalg.norm(Xn - Y) > 1e-6 for _, Y in distinct):
            distinct.append((fz, Xn))
    best_f, best_X = distinct[0]
    return Result(float(best_f), best_X, distinct, len(Z0), int(np.isfinite(f).sum()))


def unconstrained_least_squares(Ps, obs, X0):
    """L2_L2 local minimum in Euclidean coordinates with no cheirality constraint, from the
    Euclidean point X0 (3,). Returns (X (3,), cost)."""
    P = np.array(Ps, dtype=np.float64)
    o = np.array([np.ravel(v) for v in obs], dtype=np.float64)

    def r(X):
        Y = P @ np.append(X, 1.0)
        with np.errstate(all="ignore"):
            e = (Y[:, :2] / Y[:, 2:3] - o).ravel()
        return np.where(np.isfinite(e), e, 1e12)

    res = least_squares(r, np.asarray(X0, dtype=np.float64), method="lm", xtol=1e-15, ftol=1e-15,
                        gtol=1e-15, max_nfev=2000)
    return res.x, float(np.sum(res.fun ** 2))


class MultiChart:
    """The chart of :class:`Chart` for many points at once (each with its own first seen view as
    reference), views padded to the longest track; costs(Z, idx) evaluates row i at point idx[i]."""

    def __init__(self, Ps, xs, norm, X0):
        P = np.array([np.asarray(Pv, dtype=np.float64) for Pv in Ps])  # (V, 3, 4)
        obs = np.array([np.asarray(x, dtype=np.float64).T for x in xs])  # (V, M, 2)
        seen = np.isfinite(obs[:, :, 0])  # (V, M)
        V, M = seen.shape
        L = int(seen.sum(axis=0).max())
        self.norm = norm
        self.A = np.zeros((M, L, 3, 4))
        self.obs = np.zeros((M, L, 2))
        self.mask = np.zeros((M, L), dtype=bool)
        self.rho0 = np.ones(M)
        self.B = np.zeros((M, 4, 4))
        for j in range(M):
            vs = np.flatnonzero(seen[:, j])
            M0, p0 = P[vs[0], :, :3], P[vs[0], :, 3]
            Minv = np.linalg.inv(M0)
            C = -Minv @ p0
            y = P[vs[0]] @ X0[:, j]
            rho0 = abs(X0[3, j] / y[2]) if abs(y[2]) > 0 and X0[3, j] != 0 else 1.0
            rho0 = rho0 if rho0 > 0 else 1.0
            B = np.zeros((4, 4))
            B[:3, :3] = Minv
            B[:3, 3] = rho0 * C
            B[3, 3] = rho0
            self.B[j] = B
            self.rho0[j] = rho0
            self.A[j, :len(vs)] = P[vs] @ B
            self.obs[j, :len(vs)] = obs[vs, j]
            self.mask[j, :len(vs)] = True

    def to_chart(self, X):
        """Homogeneous 4×M → Z (M, 3) (NaN rows where X is not in front of the reference view)."""
        aug = np.linalg.solve(self.B, X.T[:, :, None])[:, :, 0]  # (a', b', 1', ρ') up to scale
        with np.errstate(all="ignore"):
            Z = np.column_stack([aug[:, 0] / aug[:, 2], aug[:, 1] / aug[:, 2], aug[:, 3] / aug[:, 2]])
        Z[~(Z[:, 2] >= 0)] = np.nan
        return Z

    def homog(self, Z):
        aug = np.column_stack([Z[:, 0], Z[:, 1], np.ones(len(Z)), Z[:, 2]])
        return np.einsum("mij,mj->im", self.B, aug)

    def costs(self, Z, idx):
        aug = np.column_stack([Z[:, 0], Z[:, 1], np.ones(len(Z)), Z[:, 2]])
        M, L = self.mask.shape
        if len(idx) == M and np.array_equal(idx, np.arange(M)):  # the common case: no gather
            A, m, o = self.A, self.mask, self.obs
        else:
            A, m, o = self.A[idx], self.mask[idx], self.obs[idx]
        Y = np.matmul(A.reshape(len(Z), L * 3, 4), aug[:, :, None]).reshape(len(Z), L, 3)
        with np.errstate(all="ignore"):
            du = Y[:, :, 0] / Y[:, :, 2] - o[:, :, 0]
            dv = Y[:, :, 1] / Y[:, :, 2] - o[:, :, 1]
            t = term_cost((du, dv), self.norm)
            c = np.where(m, t, 0.0).sum(axis=1)
        ok = (Z[:, 2] >= 0) & np.all(~m | (Y[:, :, 2] > 0), axis=1) & np.isfinite(c)
        return np.where(ok, c, np.inf)


def polish_many(Ps, xs, X0, norm, iters=400):
    """A local method for every point at once: Nelder–Mead (vectorised over points, infeasible
    points cost +inf) from the homogeneous start points X0 (4×M, in front of every camera that sees
    them), under norm. Returns the polished homogeneous points 4×M (the start where it did not
    improve, NaN where the start is unusable). Points are grouped by track length (no padding)."""
    X0 = np.asarray(X0, dtype=np.float64)
    n_seen = np.sum([np.isfinite(np.asarray(x, dtype=np.float64)[0]) for x in xs], axis=0)
    out = np.full(X0.shape, np.nan)
    for k in np.unique(n_seen):
        if k < 2:
            continue
        sel = np.flatnonzero(n_seen == k)
        out[:, sel] = _polish_group(Ps, [np.asarray(x, dtype=np.float64)[:, sel] for x in xs], X0[:, sel],
                                    norm, iters)
    return out


def _polish_group(Ps, xs, X0, norm, iters):
    mc = MultiChart(Ps, xs, norm, X0)
    Z0 = mc.to_chart(X0)
    ok = np.all(np.isfinite(Z0), axis=1)
    ok &= np.isfinite(mc.costs(np.where(ok[:, None], Z0, 0.0), np.arange(len(Z0))))
    out = np.full(X0.shape, np.nan)
    idx = np.flatnonzero(ok)
    if idx.size == 0:
        return out

    class _Sub:  # the NM batch addresses rows 0..k-1; map them to the points idx
        def costs(self, Z, rows):
            return mc.costs(Z, idx[rows])

    z0 = Z0[idx]
    step = np.column_stack([np.full(idx.size, 0.5), np.full(idx.size, 0.5), np.maximum(0.05 * z0[:, 2], 1e-3)])
    Z = _nelder_mead_batch(_Sub(), z0, iters=iters, step=step)
    f0 = mc.costs(z0, idx)
    f1 = mc.costs(Z, idx)
    Z = np.where((f1 <= f0)[:, None], Z, z0)
    out[:, idx] = mc.homog(Z)
    return out
