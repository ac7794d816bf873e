"""The information matrix's arithmetic against numpy's own: inverse, least squares, conditioning."""

from __future__ import annotations

import numpy as np
import pytest

from testbed.criteria.classical import observation_condition_number
from testbed.errors import IdentifiabilityError
from testbed.estimator.information import (
    check_identifiability,
    dead_columns,
    information_condition_number,
    information_matrix,
    inverse_information,
    jacobi_scaled,
    scaled_cholesky,
    scaled_least_squares_step,
)
from testbed.robot.parameters import parameter_set

# columns in units ten orders of magnitude apart, like mm, rad and rad/(N*m)
UNITS = np.array([1.0, 1e3, 1e-4, 1e6, 1e-2])


def _random_plans(rng, n=4, m=6):
    return rng.normal(size=(n, m, 3, len(UNITS))) * UNITS


def test_information_condition_number_is_the_square_of_the_observation_one(rng):
    plan_b = _random_plans(rng)
    information = information_condition_number(plan_b)
    assert np.all(information > 1) and np.all(np.isfinite(information))
    np.testing.assert_allclose(information, observation_condition_number(plan_b) ** 2, rtol=1e-10)


def test_information_condition_number_of_a_hand_computed_plan():
    # M = [[2, 1], [1, 5]]: D M D = [[1, c], [c, 1]] with c = 1/√10, eigenvalues 1 ± c
    plan_b = np.array([[[1.0, 0.0], [0.0, 2.0], [0.0, 0.0]], [[1.0, 1.0], [0.0, 0.0], [0.0, 0.0]]])
    c = 1 / np.sqrt(10)
    np.testing.assert_allclose(information_condition_number(plan_b), (1 + c) / (1 - c),
                               rtol=1e-14)


def test_scaled_cholesky_and_inverse_agree_with_numpy_inv(rng):
    plan_b = _random_plans(rng)
    info = information_matrix(plan_b)
    expected = np.linalg.inv(info)
    scale, chol, ok = scaled_cholesky(info)
    assert np.all(ok)
    scaled_inverse = np.linalg.inv(chol @ np.swapaxes(chol, -1, -2))
    np.testing.assert_allclose(scale[..., :, None] * scaled_inverse * scale[..., None, :], expected,
                               rtol=1e-9)
    np.testing.assert_allclose(inverse_information(plan_b), expected, rtol=1e-9)


def test_scaled_cholesky_flags_singular_plans_and_keeps_the_batch_finite(rng):
    plan_b = _random_plans(rng, n=3)
    plan_b[1, ..., 2] = 0.0  # a zero column
    plan_b[2, ..., 1] = 7.0 * plan_b[2, ..., 0]  # two collinear columns
    info = information_matrix(plan_b)
    scaled, _ = jacobi_scaled(info)
    np.testing.assert_allclose(np.diagonal(scaled[0]), 1.0, rtol=1e-14)
    assert np.all(scaled[1, 2] == 0) and np.all(np.isfinite(scaled))
    _, chol, ok = scaled_cholesky(info)
    assert ok.tolist() == [True, False, False] and np.all(np.isfinite(chol))
    assert information_condition_number(plan_b).tolist()[1:] == [np.inf, np.inf]


def test_scaled_least_squares_step_is_the_least_squares_solution(rng):
    jac = _random_plans(rng, n=3)
    residual = rng.normal(size=jac.shape[:-1])
    dx, dz_norm, scale = scaled_least_squares_step(jac, residual)
    for t in range(3):
        rows = jac[t].reshape(-1, len(UNITS))
        norms = np.linalg.norm(rows, axis=0)  # numpy's SVD solve, on columns of like size
        expected, *_ = np.linalg.lstsq(rows / norms, residual[t].reshape(-1), rcond=None)
        np.testing.assert_allclose(dx[t], expected / norms, rtol=1e-12)
    rms = np.sqrt(np.mean(jac.reshape(3, -1, len(UNITS)) ** 2, axis=1))
    np.testing.assert_allclose(scale, rms, rtol=1e-14)
    np.testing.assert_allclose(dz_norm, np.linalg.norm(rms * dx, axis=-1), rtol=1e-12)


def test_scaled_least_squares_step_raises_when_the_normal_matrix_is_singular(rng):
    jac = _random_plans(rng, n=1)
    jac[..., 3] = 0.0
    with pytest.raises(IdentifiabilityError, match="became singular"):
        scaled_least_squares_step(jac, rng.normal(size=jac.shape[:-1]))


def test_dead_columns_are_judged_within_their_kind_and_named(rng):
    params = parameter_set(["a1", "a2", "theta2", "theta3"])
    plan_b = rng.normal(size=(6, 3, 4))
    plan_b[..., 1] *= 1e-12  # a2: rounding noise next to a1, the same unit
    plan_b[..., 2:] *= 1e-11  # both offsets tiny in mm/rad, but alike: alive
    assert dead_columns(plan_b, params).tolist() == [False, True, False, False]
    with pytest.raises(IdentifiabilityError, match=r"does not see a2\.") as info:
        check_identifiability(plan_b, params)
    assert info.value.combinations == ("a2",)
    plan_b[..., 1] = rng.normal(size=(6, 3))
    plan_b[..., 3] = 0.0
    assert dead_columns(plan_b, params).tolist() == [False, False, False, True]


def test_a_plan_that_measures_a_parameter_1e13_times_less_than_its_kin_is_blind(rng):
    """Jacobi scaling would score it like any other plan; identification refuses it (a dead
    column), so the criteria must call it singular."""
    from testbed.estimator.information import blind_plans
    from testbed.robot.parameters import parameter_set

    params = parameter_set("paper9+elastostatic5")
    plans = rng.normal(size=(3, 12, 3, len(params)))
    plans[1, ..., params.index("k4")] *= 1e-13  # k4 barely seen
    plans[2, ..., params.index("a2")] *= 1e-6  # weak, but seen
    assert blind_plans(plans, params).tolist() == [False, True, False]
    assert blind_plans(plans[1], params) and not blind_plans(plans[0], params)
