"""The Python package itself: names, Params/Report, errors, and the conic binding's plumbing
(argument conversion, settings, updates, CBF). The solver's correctness is tested elsewhere."""

import threading

import numpy as np
import pytest

import globalopt as g

# --- Params, Report, constants -------------------------------------------------------------


def test_constants_are_the_contract():
    assert (g.NORM_L2_L2, g.NORM_L2_L1, g.NORM_L1_L1) == (0, 1, 2)
    assert g.STATUS_OPTIMAL == 0 and g.STATUS_INVALID_INPUT == 5


def test_params_defaults_and_keywords():
    p = g.Params()
    assert p.isValid() and p.invalidReason() == ""
    assert p.norm == g.NORM_L2_L2 and p.relTol == 0.01 and p.polish and p.numThreads == 1
    q = g.Params(relTol=0.05, norm=g.NORM_L1_L1)
    assert q.relTol == 0.05 and q.norm == g.NORM_L1_L1
    with pytest.raises(TypeError, match="relTo"):
        g.Params(relTo=0.1)


def test_params_invalid_option_is_named():
    p = g.Params()
    p.maxIterations = 0
    assert not p.isValid()
    assert "maxIterations" in p.invalidReason()


def test_report_brief():
    r = g.Report(status=g.STATUS_OPTIMAL, cost=2.0, lowerBound=1.99, gap=0.01, message="done")
    line = r.brief()
    assert line.startswith("OPTIMAL") and "cost=2" in line and "done" in line
    assert g.Report().status == g.STATUS_INVALID_INPUT


def test_error_is_value_error():
    assert issubclass(g.error, ValueError)


# --- conic ----------------------------------------------------------------------------------

conic = pytest.importorskip("globalopt.conic")
sp = pytest.importorskip("scipy.sparse")

RESULT_KEYS = {
    "x", "y", "z", "s", "status", "iterations", "primal_objective", "dual_objective",
    "primal_residual", "dual_residual", "gap", "lower_bound", "infeasibility_certified",
    "time_setup", "time_init", "time_kkt", "time_scaling", "time_total", "kkt_dimension",
    "factor_nonzeros", "factorizations", "triangular_solves", "regularisation_bumps",
}


def soc_projection_problem(p=(1.0, 2.0)):
    """min t s.t. t ≥ ‖x − p‖, x ∈ R²: optimum 0 at x = p (as t, x = (t, x1, x2))."""
    c = np.array([1.0, 0.0, 0.0])
    G = -np.eye(3)
    h = np.array([0.0, -p[0], -p[1]])
    return c, None, None, G, h, 0, [3]


def test_solve_dense_and_sparse_agree():
    c, A, b, G, h, l, q = soc_projection_problem()
    dense = conic.solve(c, A, b, G, h, l, q)
    sparse = conic.solve(c, sp.csc_matrix((0, 3)), np.zeros(0), sp.coo_matrix(G), h, l, q)
    assert set(dense) == RESULT_KEYS
    assert dense["status"] == sparse["status"] == "OPTIMAL"
    np.testing.assert_allclose(dense["x"][1:], [1.0, 2.0], atol=1e-6)
    np.testing.assert_allclose(dense["x"], sparse["x"], atol=1e-9)
    assert isinstance(dense["x"], np.ndarray) and dense["x"].dtype == np.float64


def test_lp_with_box_has_finite_certified_bound():
    # min x s.t. 1 ≤ x ≤ 3 (two orthant rows, both box rows): optimum 1.
    c = np.array([1.0])
    G = sp.csc_matrix(np.array([[-1.0], [1.0]]))
    h = np.array([-1.0, 3.0])
    r = conic.solve(c, None, None, G, h, 2)
    assert r["status"] == "OPTIMAL"
    assert r["lower_bound"] <= 1.0 + 1e-12 and r["lower_bound"] > 1.0 - 1e-6
    lb = conic.certified_lower_bound(c, None, None, G, h, 2, [], [], None, None, r["y"], r["z"])
    assert lb <= 1.0 + 1e-12


def test_non_canonical_sparse_input_is_summed_not_modified():
    c, A, b, G, h, l, q = soc_projection_problem()
    # Column 0 holds row 0 twice (−0.5 + −0.5 = −1) and the columns' rows are out of order.
    dup = sp.csc_matrix(([-0.5, -0.5, -1.0, -1.0], [0, 0, 1, 2], [0, 2, 3, 4]), shape=(3, 3))
    assert not dup.has_canonical_format
    r = conic.solve(c, A, b, dup, h, l, q)
    assert r["status"] == "OPTIMAL"
    np.testing.assert_allclose(r["x"][1:], [1.0, 2.0], atol=1e-6)
    assert dup.nnz == 4  # the caller's matrix is left as it was


def test_unknown_setting_is_a_type_error_naming_it():
    with pytest.raises(TypeError, match="max_iteration"):
        conic.solve(*soc_projection_problem(), max_iteration=3)


def test_settings_are_applied():
    r = conic.solve(*soc_projection_problem(), max_iterations=1)
    assert r["status"] == "MAX_ITERATIONS" and r["iterations"] <= 1
    with pytest.raises(g.error, match="(?i)feas"):
        conic.solve(*soc_projection_problem(), feas_tol=-1.0)


def test_phase_times_only_with_time_phases():
    plain = conic.solve(*soc_projection_problem())
    timed = conic.solve(*soc_projection_problem(), time_phases=True)
    assert plain["time_kkt"] == 0 and plain["time_scaling"] == 0 and plain["time_total"] > 0
    assert timed["time_kkt"] > 0 and timed["time_scaling"] > 0
    assert timed["time_kkt"] + timed["time_scaling"] <= timed["time_total"]
    assert timed["iterations"] == plain["iterations"]


@pytest.mark.parametrize("spoil, name", [
    (lambda a: a.__setitem__(4, a[4][:2]), "h"),
    (lambda a: a.__setitem__(4, np.array([0.0, np.nan, 0.0])), "h"),
    (lambda a: a.__setitem__(6, [2]), "cones"),
    (lambda a: a.__setitem__(0, np.ones((3, 1))), "c"),
    (lambda a: a.__setitem__(2, np.ones(2)), "b"),
])
def test_bad_input_raises_error_naming_the_argument(spoil, name):
    args = list(soc_projection_problem())
    spoil(args)
    with pytest.raises(g.error) as info:
        conic.solve(*args)
    assert name in str(info.value)


def test_solver_updates_and_settings():
    c, A, b, G, h, l, q = soc_projection_problem()
    s = conic.Solver(c, A, b, sp.csc_matrix(G), h, l, q)
    np.testing.assert_allclose(s.solve()["x"][1:], [1.0, 2.0], atol=1e-6)
    s.update_h([0.0, -3.0, -4.0])
    np.testing.assert_allclose(s.solve()["x"][1:], [3.0, 4.0], atol=1e-6)
    s.update_g_values(-2.0 * np.ones(3))  # G = −2I: x = p / 2
    np.testing.assert_allclose(s.solve()["x"][1:], [1.5, 2.0], atol=1e-6)
    s.update_c([1.0, 0.0, 0.0])
    s.update_bounds(None, None)
    s.set_settings(max_iterations=1)
    assert s.solve()["status"] == "MAX_ITERATIONS"
    s.set_settings(verbose=0)  # the others keep their values
    assert s.solve()["status"] == "MAX_ITERATIONS"
    with pytest.raises(TypeError):
        s.set_settings(nonsense=1)
    with pytest.raises(g.error):
        s.update_h([0.0])


def test_solves_run_in_parallel_threads():
    results = [None] * 4

    def work(i):
        results[i] = conic.solve(*soc_projection_problem((i, -i)))

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i, r in enumerate(results):
        np.testing.assert_allclose(r["x"][1:], [i, -i], atol=1e-6)


def test_cbf_round_trip(tmp_path):
    c, A, b, G, h, l, q = soc_projection_problem()
    path = tmp_path / "p.cbf"
    conic.write_cbf(path, c, A, b, G, h, l, q, [], xlo=[-5, -5, -5], xhi=[5, 5, 5])
    d = conic.read_cbf(path)
    assert d["l"] == 0 and d["q"] == [3] and d["r"] == []
    np.testing.assert_array_equal(d["c"], c)
    np.testing.assert_array_equal(d["G"].toarray(), G)
    np.testing.assert_array_equal(d["h"], h)
    assert d["A"].shape == (0, 3)
    np.testing.assert_array_equal(d["xhi"], [5, 5, 5])
    r = conic.solve(d["c"], d["A"], d["b"], d["G"], d["h"], d["l"], d["q"], d["r"])
    assert r["status"] == "OPTIMAL"
