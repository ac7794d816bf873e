"""The optimised ρ0 (one bordered Cholesky factorisation per plan) against the factor-then-solve
form it replaced, kept in testbed.criteria.rho0_reference, and both against ρ0's definition
σ² tr(B0 M⁻¹ B0ᵀ)/t with an explicit inverse: values and gradients to 1e-12 relative, the same
plans called singular."""

from __future__ import annotations

import numpy as np
import pytest
from kr270 import on_kr270

from testbed.criteria.rho0 import rho0_mm, rho0_mm_one_replaced, rho0_squared_gradient
from testbed.criteria.rho0_reference import rho0_mm_reference, rho0_squared_gradient_reference
from testbed.estimator.information import information_matrix, jacobi_scaled
from testbed.planning.objective import Objective
from testbed.planning.problem import PlanningProblem

UNITS = np.array([1.0, 1e3, 1e-4, 1e6, 1e-2, 3.0, 1e-7, 1e5])  # like mm, rad and rad/(N*m)
SIGMA = 0.02


def _definition_squared(plan_b, test_b, sigma_mm):
    """σ²/t tr(B0 M⁻¹ B0ᵀ), M⁻¹ = D (D M D)⁻¹ D by numpy's inverse."""
    scaled, scale = jacobi_scaled(information_matrix(plan_b))
    p = plan_b.shape[-1]
    rows = test_b.reshape(-1, p) * scale[..., None, :]
    return sigma_mm**2 / test_b.shape[-3] * np.einsum("...ip,...pq,...iq->...", rows,
                                                       np.linalg.inv(scaled), rows)


def _relative_error(value, reference):
    scale = np.max(np.abs(reference), axis=tuple(range(1, reference.ndim)), keepdims=True)
    return np.max(np.abs(value - reference) / scale)


@pytest.mark.parametrize("tests", [1, 3])
def test_rho0_and_its_gradient_equal_the_reference_on_badly_scaled_random_plans(rng, tests):
    plan_b = rng.normal(size=(300, 12, 3, len(UNITS))) * UNITS
    test_b = rng.normal(size=(tests, 3, len(UNITS))) * UNITS
    fast = rho0_squared_gradient(plan_b, test_b, SIGMA)
    reference = rho0_squared_gradient_reference(plan_b, test_b, SIGMA)
    for value, expected in zip(fast, reference, strict=True):
        assert _relative_error(value, expected) < 1e-12
    np.testing.assert_allclose(fast[0], _definition_squared(plan_b, test_b, SIGMA), rtol=1e-12)
    np.testing.assert_allclose(rho0_mm(plan_b, test_b, SIGMA),
                               rho0_mm_reference(plan_b, test_b, SIGMA), rtol=1e-12)


@pytest.mark.parametrize("scenario", ["geometric", "cell"])
def test_rho0_and_its_gradient_equal_the_reference_on_the_scenarios_plans(scenario):
    problem = PlanningProblem(on_kr270(scenario), 12)
    objective = Objective(problem)
    q, force = problem.sample_experiments(np.random.default_rng(7), 40 * 12)
    plan_b = objective.observation(q.reshape(40, 12, -1), force.reshape(40, 12))
    plan_b = plan_b.reshape(40, 12, -1, len(objective.parameters))
    args = (plan_b, objective.test_b, objective.sigma_mm)
    fast, reference = rho0_squared_gradient(*args), rho0_squared_gradient_reference(*args)
    assert np.all(np.isfinite(fast[0]))
    for value, expected in zip(fast, reference, strict=True):
        assert _relative_error(value, expected) < 1e-12
    np.testing.assert_allclose(fast[0], _definition_squared(*args), rtol=1e-12)


def test_singular_plans_score_inf_with_zero_gradient_as_in_the_reference(rng):
    plan_b = rng.normal(size=(4, 6, 3, len(UNITS))) * UNITS
    plan_b[1, ..., 2] = 0.0  # a zero column
    plan_b[2, ..., 4] = 7.0 * plan_b[2, ..., 0]  # two collinear columns
    test_b = rng.normal(size=(1, 3, len(UNITS))) * UNITS
    fast = rho0_squared_gradient(plan_b, test_b, SIGMA)
    reference = rho0_squared_gradient_reference(plan_b, test_b, SIGMA)
    assert np.isinf(fast[0]).tolist() == [False, True, True, False]
    np.testing.assert_array_equal(np.isinf(fast[0]), np.isinf(reference[0]))
    assert not np.any(fast[1][1:3]) and not np.any(fast[2][1:3])
    finite = ~np.isinf(reference[0])
    np.testing.assert_allclose(fast[0][finite], reference[0][finite], rtol=1e-12)


def test_one_plan_without_a_batch_axis_equals_its_batched_value(rng):
    plan_b = rng.normal(size=(5, 12, 3, len(UNITS))) * UNITS
    test_b = rng.normal(size=(2, 3, len(UNITS))) * UNITS
    batched = rho0_mm(plan_b, test_b, SIGMA)
    assert [float(rho0_mm(plan_b[i], test_b, SIGMA)) for i in range(5)] == pytest.approx(
        batched.tolist(), rel=1e-14)


def _replaced(plan_b, position, candidates_b):
    plans = np.broadcast_to(plan_b, (len(candidates_b),) + plan_b.shape).copy()
    plans[:, position] = candidates_b
    return plans


@pytest.mark.parametrize("scenario", ["geometric", "cell"])
def test_rho0_with_one_experiment_replaced_equals_rho0_of_the_new_plans(scenario):
    problem = PlanningProblem(on_kr270(scenario), 12)
    objective = Objective(problem)
    q, force = problem.sample_experiments(np.random.default_rng(3), 600)
    pool_b = objective.observation(q, force)
    for position in (0, 7):
        updated = rho0_mm_one_replaced(pool_b[:12], position, pool_b, objective.test_b,
                                       objective.sigma_mm)
        full = rho0_mm(_replaced(pool_b[:12], position, pool_b), objective.test_b,
                       objective.sigma_mm)
        np.testing.assert_allclose(updated, full, rtol=1e-12)


def test_rho0_with_one_replaced_recomputes_what_the_update_would_cancel(rng):
    plan_b = rng.normal(size=(12, 3, len(UNITS))) * UNITS
    plan_b[3, :, 1] *= 1e4  # the plan sees parameter 1 through experiment 3 mostly
    test_b = rng.normal(size=(1, 3, len(UNITS))) * UNITS
    candidates = rng.normal(size=(50, 3, len(UNITS))) * UNITS
    candidates[::2, :, 1] *= 1e4  # half of them take over: rho0² drops far below the rest's
    updated = rho0_mm_one_replaced(plan_b, 3, candidates, test_b, SIGMA)
    full = rho0_mm_reference(_replaced(plan_b, 3, candidates), test_b, SIGMA)
    np.testing.assert_allclose(updated, full, rtol=1e-12)


def test_rho0_with_one_replaced_declines_when_the_rest_of_the_plan_is_singular(rng):
    plan_b = rng.normal(size=(6, 3, len(UNITS))) * UNITS
    plan_b[1:, :, 2] = 0.0  # only experiment 0 sees parameter 2
    candidates = rng.normal(size=(4, 3, len(UNITS))) * UNITS
    test_b = rng.normal(size=(1, 3, len(UNITS))) * UNITS
    assert rho0_mm_one_replaced(plan_b, 0, candidates, test_b, SIGMA) is None
    assert rho0_mm_one_replaced(plan_b, 1, candidates, test_b, SIGMA) is not None
