"""J = dp_smr/dΠ against central differences of the perturbed MuJoCo model (the other engine)."""

from __future__ import annotations

import numpy as np
import pytest
from reference_engines import mujoco_points, random_deviation

from testbed.estimator.geometric_jacobian import (
    geometric_jacobian,
    geometric_jacobian_derivative,
    identification_jacobian,
    point_jacobian,
)
from testbed.robot.parameters import Deviation, parameter_set
from testbed.robot.perturbation import perturb_spec

GEOMETRIC12 = parameter_set("geometric12")


def test_jacobian_matches_mujoco_finite_differences_for_every_parameter(robot, chain, rng):
    base = random_deviation(rng)
    q = robot.random_configurations(rng, 100)
    jac = identification_jacobian(chain, q, GEOMETRIC12, deviation=base)
    for col, spec in enumerate(GEOMETRIC12.specs):
        step = 1e-3 if spec.kind == "length" else 1e-6  # mm, rad
        shifted = []
        for sign in (1.0, -1.0):
            values = base.values.copy()
            values[col] += sign * step
            model = perturb_spec(robot.spec(), Deviation(GEOMETRIC12, values), robot).compile()
            shifted.append(mujoco_points(model, q)[:, 1])
        numeric = (shifted[0] - shifted[1]) / (2 * step)
        scale = np.linalg.norm(numeric, axis=1, keepdims=True)
        assert np.all(np.abs(jac[:, :, col] - numeric) <= 1e-6 * scale), spec.name


def test_jacobian_derivative_matches_finite_differences_of_the_jacobian(robot, chain, rng):
    q = robot.random_configurations(rng, 50)
    analytic = geometric_jacobian_derivative(chain.forward(q), GEOMETRIC12)
    step = 1e-6
    for k in range(6):
        dq = step * np.eye(6)[k]
        numeric = (
            geometric_jacobian(chain.forward(q + dq), GEOMETRIC12)
            - geometric_jacobian(chain.forward(q - dq), GEOMETRIC12)
        ) / (2 * step)
        scale = np.abs(analytic[:, k]).max()
        assert np.abs(analytic[:, k] - numeric).max() <= 1e-6 * scale


def test_jacobian_columns_follow_the_requested_set_order(robot, chain, rng):
    q = robot.random_configurations(rng, 10)
    full = identification_jacobian(chain, q, GEOMETRIC12)
    paper9 = identification_jacobian(chain, q, "paper9")
    for col, name in enumerate(parameter_set("paper9").names):
        assert np.array_equal(paper9[:, :, col], full[:, :, GEOMETRIC12.index(name)])


def test_chunked_and_single_pass_jacobians_are_identical(robot, chain, rng):
    q = robot.random_configurations(rng, 1000)
    assert np.array_equal(
        identification_jacobian(chain, q, "paper9", chunk=128),
        identification_jacobian(chain, q, "paper9", chunk=10_000),
    )


def test_compliances_have_no_geometric_jacobian(chain):
    with pytest.raises(KeyError, match="elastostatic matrix"):
        geometric_jacobian(chain.forward(np.zeros(6)), "paper9+k2")


def test_a_poses_point_jacobian_is_kept_read_only_and_equals_the_cross_products(chain, rng):
    pose = chain.forward(rng.uniform(-np.pi, np.pi, size=(7, chain.n_joints)))
    v, w = point_jacobian(pose)
    again, _ = point_jacobian(pose)
    assert again is v and not v.flags.writeable
    with pytest.raises(ValueError):
        v[0, 0, 0] = 0.0  # a caller cannot change what the next one reads
    arms = pose.point("smr")[:, None, :] - pose.origins  # p - o_j, the definition
    np.testing.assert_allclose(v, np.cross(pose.axes, arms), rtol=0, atol=1e-9)
    np.testing.assert_array_equal(w, pose.axes)
