"""The optimised ρ0 (one bordered Cholesky factorisation per plan) against the factor-then-solve
form it replaced, kept in testbed.criteria.rho0_reference, and both against ρ0's definition
σ² tr(B0 M⁻¹ B0ᵀ)/t with an explicit inverse: values and gradients to 1e-12 relative, the same
plans called singular."""

from __future__ import annotations

import numpy as np
import pytest
from kr270 import on_kr270

from testbed.criteria.rho0 import rho0_mm, rho0_squared_gradient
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
