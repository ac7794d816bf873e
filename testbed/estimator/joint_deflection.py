"""How far the model predicts the joints give under a pose's load and the arm's weight.

The estimator's joint springs (:mod:`~testbed.estimator.estimator_model`) at the nominal geometry
and the robot file's compliances k: the joints stand at q + δ with

    δ = k ⊙ τ(q + δ),    τ = Jᵀ w at the SMR + τ_c - g (the weight, :mod:`~testbed.estimator.arm_weight`),

solved by fixed-point iteration as the model solves it. Where a plan is checked against the cell,
its poses are checked where the arm will stand, q + δ, not where it is commanded (the sag reaches
millimetres at the SMR, and tenths of a degree at the tool).
"""

from __future__ import annotations

import numpy as np

from testbed.errors import ConvergenceError
from testbed.estimator.arm_weight import ArmWeight
from testbed.estimator.elastostatic import joint_torques_Nm
from testbed.estimator.serial_chain import SerialChain
from testbed.robot.wrench import Wrench

_TOLERANCE_RAD = 1e-12  # the largest change of δ between sweeps at convergence
_MAX_SWEEPS = 40


def joint_deflection_rad(chain: SerialChain, compliances_rad_per_Nm, q_rad, force_N=None,
                         weight: ArmWeight | None = None) -> np.ndarray:
    """δ, the joints' deflection at the commanded configurations, shape (..., n), in [rad] ([m]).

    Args:
        chain: The nominal chain.
        compliances_rad_per_Nm: k, shape (n,), in [rad/(N*m)] ([m/N] for a slide).
        q_rad: Commanded configurations, shape (..., n), in [rad].
        force_N: Forces on the SMR, shape (..., 3), in [N]; None for none.
        weight: The arm's weight, or None (the links weigh nothing).

    Raises:
        ConvergenceError: the springs do not settle (compliances far beyond a real robot's).
    """
    q = np.asarray(q_rad, dtype=float)
    k = np.asarray(compliances_rad_per_Nm, dtype=float)
    force = np.zeros(q.shape[:-1] + (3,)) if force_N is None else np.broadcast_to(
        np.asarray(force_N, dtype=float), q.shape[:-1] + (3,))
    delta = np.zeros_like(q)
    if not np.any(k) or (weight is None and not np.any(force)):
        return delta
    load = Wrench(force, np.zeros_like(force))
    for _ in range(_MAX_SWEEPS):
        pose = chain.forward(q + delta)
        tau = joint_torques_Nm(pose, load)
        if weight is not None:
            tau = tau + weight.torques_Nm(pose)
        new = k * tau
        change = float(np.max(np.abs(new - delta))) if new.size else 0.0
        delta = new
        if change < _TOLERANCE_RAD:
            return delta
    raise ConvergenceError(f"the joint springs did not settle in {_MAX_SWEEPS} sweeps (last change "
                           f"{change:.2e} rad): check the compliances (µrad/(N*m) are 1e-6)")
