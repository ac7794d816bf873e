"""The damped solver at the edge of the model's region and at its round-off floor.

A model that cannot be evaluated beyond some parameter value (as the weighed model's joint statics
stop converging at large compliances) with its least-squares minimum beyond it: the solver must
say so, not report convergence at the edge, and must not evaluate the whole batch set by set.
The model here is a test double with a closed-form answer: p(x) = x·u at every pose, so the
least-squares x is the mean of u·measured.
"""

from __future__ import annotations

import numpy as np

from testbed.errors import ConvergenceError
from testbed.estimator.gauss_newton import levenberg_marquardt
from testbed.pose_set import PoseSet
from testbed.robot.wrench import Wrench

EDGE = 1.0  # the double cannot evaluate x above this


class _Parameters:
    names = ("x",)

    def __len__(self):
        return 1


class LinearWithEdge:
    """p(x; pose) = x·u [mm] along a fixed unit u, undefined (ConvergenceError) for x > EDGE;
    counts its batch evaluations."""

    parameters = _Parameters()

    def __init__(self):
        self.calls = 0
        self.u = np.array([0.6, 0.0, 0.8])

    def predict_with_jacobian(self, values, q_rad, wrench=None, target=None):
        self.calls += 1
        x = np.asarray(values, dtype=float).reshape(-1)  # (T,): one parameter
        if np.any(x > EDGE):
            raise ConvergenceError("beyond the edge")
        m = len(q_rad)
        pred = x[:, None, None] * self.u[None, None, :] * np.ones((1, m, 1))
        jac = np.broadcast_to(self.u[None, None, :, None], (len(x), m, 3, 1)).copy()
        return pred, jac


def _poses(m=4):
    return PoseSet(np.zeros((m, 6)), Wrench.zero((m,)))


def test_a_minimum_beyond_the_models_edge_is_reported_as_such_not_as_convergence():
    model, poses = LinearWithEdge(), _poses()
    inside, beyond = 0.4, 2.0  # the least-squares x of each set (closed form)
    measured = np.stack([np.tile(x * model.u, (4, 1)) for x in (inside, beyond)])
    result = levenberg_marquardt(model, poses, measured)
    assert result.converged.tolist() == [True, False]
    assert result.stop_reason[1] == "statics"
    assert abs(result.estimate[0, 0] - inside) < 1e-12
    assert result.estimate[1, 0] <= EDGE


def test_a_set_the_model_cannot_evaluate_costs_a_few_evaluations_not_one_per_set():
    model, poses = LinearWithEdge(), _poses()
    sets = 64
    targets = np.full(sets, 0.5)
    targets[17] = 2.0  # one set whose Gauss–Newton step leaves the region
    measured = targets[:, None, None] * np.tile(model.u, (sets, 4, 1))
    result = levenberg_marquardt(model, poses, measured)
    assert result.converged.sum() == sets - 1 and not result.converged[17]
    np.testing.assert_allclose(result.estimate[result.converged, 0], 0.5, rtol=0, atol=1e-12)
    # the first step: the batch at nominal, the batch after the step, then halves around the
    # failing set, 2 log2(64) = 12 evaluations (one per set would be 64)
    model.calls = 0
    levenberg_marquardt(model, poses, measured, max_iterations=1)
    assert model.calls <= 2 + 2 * 6
