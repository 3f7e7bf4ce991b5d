"""The project's own interior-point conic solver (DESIGN.md §7), for tests and experiments.

    minimise  cᵀx   subject to  A x = b,  G x + s = h,  s ∈ K,
    K = R₊^l × Q^{q_1} × … × Qr^{r_1} × …   (in that order along the rows of G)

Q is the second-order cone s₀ ≥ ‖s̄‖, Qr the rotated cone 2·u·v ≥ ‖w̄‖², u, v ≥ 0 (CBF "QR").
A and G are scipy.sparse matrices (any format; converted to CSC) or dense arrays; A may be
None when b is empty. xlo/xhi are optional bounds that only make the certified lower bound
finite. Settings are keyword arguments named as conic::Settings in snake_case (an unknown
name raises TypeError). Results are dicts: see :func:`solve`.
"""

import numpy as np

from . import _globalopt
from ._sparse import from_csc, to_csc

_c = _globalopt.conic

SETTINGS = tuple(n for n in dir(_c.Settings) if not n.startswith("_"))
"""Names accepted as keyword settings."""


def _vec(v):
    return None if v is None else np.ascontiguousarray(v, dtype=float)


def _problem(c, A, b, G, h, l, q=(), r=(), xlo=None, xhi=None):
    c = _vec(c)
    n = c.shape[0] if c is not None and c.ndim == 1 else 0
    b = np.zeros(0) if b is None else _vec(b)
    return _c.Problem(c, to_csc(A, "A", n), b, to_csc(G, "G", n), _vec(h), int(l),
                      [int(k) for k in q], [int(k) for k in r], _vec(xlo), _vec(xhi))


def _settings(kwargs, base=None):
    s = _c.Settings() if base is None else base
    for key, value in kwargs.items():
        if key not in SETTINGS:
            raise TypeError(f"unknown solver setting '{key}' (known: {', '.join(SETTINGS)})")
        setattr(s, key, value)
    return s


def solve(c, A, b, G, h, l, q=(), r=(), xlo=None, xhi=None, **settings):
    """Solve once. Returns a dict with 'x', 'y', 'z', 's' (numpy arrays), 'status' (a string:
    OPTIMAL, PRIMAL_INFEASIBLE, DUAL_INFEASIBLE, MAX_ITERATIONS, TIME_LIMIT, NUMERICAL_ERROR,
    EARLY_EXIT), 'iterations', 'primal_objective', 'dual_objective', 'primal_residual',
    'dual_residual', 'gap', 'lower_bound' (certified), 'infeasibility_certified', the times
    'time_setup', 'time_init', 'time_kkt', 'time_scaling', 'time_total' (s; the phases 'time_kkt'
    and 'time_scaling' are 0 unless time_phases=True), 'kkt_dimension'
    'factor_nonzeros', and the counts 'factorizations', 'triangular_solves' and
    'regularisation_bumps' (refactorisations with a larger static regularisation)."""
    return _c.solve(_problem(c, A, b, G, h, l, q, r, xlo, xhi), _settings(settings))


class Solver:
    """One problem shape, set up once (ordering, symbolic factorisation); update the numbers
    and solve again. ``update_g_values`` takes G's values in the storage order of its canonical
    CSC form (for dense G: the non-zeros in column-major order)."""

    def __init__(self, c, A, b, G, h, l, q=(), r=(), xlo=None, xhi=None, **settings):
        self._solver = _c.Solver(_problem(c, A, b, G, h, l, q, r, xlo, xhi), _settings(settings))

    def solve(self):
        """Solve with the current numbers; the same dict as :func:`solve`."""
        return self._solver.solve()

    def update_c(self, c):
        self._solver.update_c(_vec(c))

    def update_b(self, b):
        self._solver.update_b(np.zeros(0) if b is None else _vec(b))

    def update_h(self, h):
        self._solver.update_h(_vec(h))

    def update_g_values(self, values):
        self._solver.update_g_values(_vec(values))

    def update_bounds(self, xlo, xhi):
        self._solver.update_bounds(_vec(xlo), _vec(xhi))

    def set_settings(self, **settings):
        """Change the given settings; the others keep their current values."""
        self._solver.set_settings(_settings(settings, self._solver.settings))


def certified_lower_bound(c, A, b, G, h, l, q, r, xlo, xhi, y, z):
    """Weak-duality lower bound for the dual point (y, z), valid in floating point."""
    return _c.certified_lower_bound(_problem(c, A, b, G, h, l, q, r, xlo, xhi), _vec(y), _vec(z))


def check_infeasibility_certificate(c, A, b, G, h, l, q, r, xlo, xhi, y, z):
    """True if (y, z) proves the problem infeasible on the box xlo ≤ x ≤ xhi."""
    return _c.check_infeasibility_certificate(_problem(c, A, b, G, h, l, q, r, xlo, xhi), _vec(y), _vec(z))


def write_cbf(path, c, A, b, G, h, l, q=(), r=(), xlo=None, xhi=None):
    """Write the problem to path in CBF (Conic Benchmark Format); xlo/xhi, if given, go into
    comment lines that other readers skip (see src/conic/cbf.hpp)."""
    _c.write_cbf(str(path), _problem(c, A, b, G, h, l, q, r, xlo, xhi))


def read_cbf(path):
    """Read a CBF file: dict(c, A (scipy csc), b, G (scipy csc), h, l, q, r, xlo, xhi); xlo and
    xhi are empty arrays when the file has no bounds."""
    p = _c.read_cbf(str(path))
    return {"c": p.c, "A": from_csc(p.A), "b": p.b, "G": from_csc(p.G), "h": p.h,
            "l": p.l, "q": list(p.q), "r": list(p.r), "xlo": p.xlo, "xhi": p.xhi}


__all__ = ["solve", "Solver", "certified_lower_bound", "check_infeasibility_certificate",
           "write_cbf", "read_cbf", "SETTINGS"]
