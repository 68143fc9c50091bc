"""The solver layer (jampin.solvers): Clarabel against HiGHS, statuses, setup reuse."""

from __future__ import annotations

import clarabel
import numpy as np
import pytest
from scipy.optimize import linprog

from jampin import solvers
from jampin.solvers import ConeProgram, LinearProgram, SolverCache, Status


def test_every_clarabel_status_is_mapped():
    names = [n for n in dir(clarabel.SolverStatus) if not n.startswith("_") and n[0].isupper()]
    assert len(names) >= 12
    for name in names:
        assert solvers.map_status(str(getattr(clarabel.SolverStatus, name))) is not Status.UNKNOWN, name
    assert solvers.map_status("SomethingNew") is Status.UNKNOWN


def random_program(rng: np.random.Generator) -> LinearProgram:
    """A bounded feasible LP: x0 is feasible, every variable has at least one bound."""
    n, m, p = int(rng.integers(2, 7)), int(rng.integers(1, 6)), int(rng.integers(0, 3))
    x0 = rng.uniform(-1.0, 1.0, n)
    A_ub, A_eq = rng.normal(size=(m, n)), rng.normal(size=(p, n))
    lower = np.where(rng.random(n) < 0.8, -2.0, -np.inf)
    upper = np.where(np.isfinite(lower) & (rng.random(n) < 0.3), np.inf, 2.0)
    return LinearProgram.build(
        rng.normal(size=n), A_ub, A_ub @ x0 + rng.uniform(0, 1, m), A_eq, A_eq @ x0, lower, upper
    )


def highs(problem: LinearProgram):
    return linprog(
        problem.cost,
        A_ub=problem.A_ub,
        b_ub=problem.b_ub,
        A_eq=problem.A_eq if len(problem.b_eq) else None,
        b_eq=problem.b_eq if len(problem.b_eq) else None,
        bounds=[(None if not np.isfinite(l) else l, None if not np.isfinite(u) else u)
                for l, u in zip(problem.lower, problem.upper)],
        method="highs",
    )


def test_optimal_values_match_highs_fresh_and_reused():
    rng = np.random.default_rng(4)
    cache = SolverCache()
    compared = 0
    for _ in range(60):
        problem = random_program(rng)
        oracle = highs(problem)
        for solution in (solvers.solve(problem), cache.solve(problem)):
            if oracle.status == 3:  # unbounded
                assert solution.status in (Status.UNBOUNDED, Status.ALMOST_UNBOUNDED)
                continue
            assert oracle.status == 0 and solution.found
            assert solution.objective == pytest.approx(oracle.fun, abs=1e-6, rel=1e-6)
            assert problem.violation(solution.x) <= 1e-7
            compared += 1
    assert compared >= 80 and cache.updates > 0


def test_duals_satisfy_stationarity():
    """cost + A_eqᵀy + A_ubᵀz + z_upper − z_lower = 0 at an optimum."""
    rng = np.random.default_rng(8)
    for _ in range(20):
        problem = random_program(rng)
        solution = solvers.solve(problem)
        if not solution.found:
            continue
        gradient = (
            problem.cost
            + problem.A_eq.T @ solution.eq_duals
            + problem.A_ub.T @ solution.ub_duals
            + solution.upper_duals
            - solution.lower_duals
        )
        assert np.abs(gradient).max() <= 1e-6
        assert solution.ub_duals.min() >= -1e-9 and solution.duality_gap <= 1e-6


def test_infeasible_problem_is_reported_with_its_farkas_duals():
    # x ≤ -1 and -x ≤ -1 (x ≥ 1): infeasible
    problem = LinearProgram.build(np.zeros(1), np.array([[1.0], [-1.0]]), np.array([-1.0, -1.0]))
    solution = solvers.solve(problem)
    assert solution.status is Status.INFEASIBLE and not solution.found
    y = solution.ub_duals / solution.ub_duals.sum()  # yᵀA = 0, yᵀb < 0 proves it
    assert abs(y @ problem.A_ub[:, 0]) <= 1e-9 and y @ problem.b_ub < 0


def test_setup_reuse_only_overwrites_values():
    rng = np.random.default_rng(2)
    cache = SolverCache()
    first = random_program(rng)
    cache.solve(first)
    for _ in range(5):
        again = LinearProgram.build(
            rng.normal(size=len(first.cost)), rng.normal(size=first.A_ub.shape), first.b_ub + 1.0,
            rng.normal(size=first.A_eq.shape), first.b_eq, first.lower, first.upper,
        )
        reused, fresh = cache.solve(again), solvers.solve(again)
        assert reused.reused and not fresh.reused and reused.status is fresh.status
        if fresh.found:
            assert reused.objective == pytest.approx(fresh.objective, rel=1e-6, abs=1e-7)
    assert cache.setups == 1 and cache.updates == 5


def test_cone_program_reaches_the_distance_to_the_cone_boundary():
    # maximize t with ‖(x, 0.4)‖ ≤ 1 − t and x = 0.3: t* = 1 − 0.5 = 0.5 (variables [t, x])
    problem = ConeProgram(
        cost=np.array([-1.0, 0.0]),
        A_eq=np.array([[0.0, 1.0]]),
        b_eq=np.array([0.3]),
        A_cone=np.array([[1.0, 0.0], [0.0, -1.0], [0.0, 0.0]]),
        b_cone=np.array([1.0, 0.0, 0.4]),
        cones=(3,),
    )
    solution = solvers.solve_cone(problem)
    assert solution.found and not solution.reused
    assert solution.x == pytest.approx([0.5, 0.3], abs=1e-7)
    assert solution.objective == pytest.approx(-0.5, abs=1e-7)
    s = problem.b_cone - problem.A_cone @ solution.x
    assert np.hypot(s[1], s[2]) <= s[0] + 1e-8


def test_infeasible_cone_program_is_reported():
    # ‖(1, 0)‖ ≤ x with x = 0.5: no point
    problem = ConeProgram(
        np.zeros(1), np.array([[1.0]]), np.array([0.5]), np.array([[-1.0], [0.0], [0.0]]),
        np.array([0.0, 1.0, 0.0]), (3,),
    )
    solution = solvers.solve_cone(problem)
    assert solution.status is Status.INFEASIBLE and not solution.found
