"""The observation matrix B(q, w) of Wu et al. eq. 7-8: Δp = B ΔX + ε, batched over experiments.

Columns follow the parameter set's order: geometric parameters take their column from the
identification Jacobian J (Wu et al. eq. 5), compliances from the elastostatic matrix A (Wu et al. eq. 9), so
one function covers the three cases of eq. 8 ([J 0], [0 A], [J A]) and any union of named sets.
The ``k_mass`` columns (the weight's sag beyond the nominal masses) are 0 here: only the arm's
weight moves them, and :meth:`~testbed.estimator.arm_weight.ArmWeight.observation_columns` adds
them with the weight's share of the compliance columns.
"""

from __future__ import annotations

import numpy as np

from testbed.estimator.elastostatic import compliance_matrix, compliance_matrix_derivative
from testbed.estimator.geometric_jacobian import geometric_jacobian, geometric_jacobian_derivative
from testbed.estimator.serial_chain import ChainPose
from testbed.robot.wrench import Wrench


def observation_matrix(pose: ChainPose, wrench: Wrench | None, parameters, point: str = "smr"):
    """B for experiments at ``pose`` under ``wrench``, shape (..., 3, p).

    Units: [mm/mm] for lengths, [mm/rad] for angles, [mm per rad/(N*m)] for compliances.
    """
    params = pose.chain.parameters.parameter_set(parameters)
    return _assemble(params, pose, wrench, point, geometric_jacobian, compliance_matrix)


def observation_matrix_derivative(pose: ChainPose, wrench: Wrench | None, parameters, point="smr"):
    """dB/dq, shape (..., n, 3, p): entry [..., k, :, c] = d(column c)/d(q_k)."""
    params = pose.chain.parameters.parameter_set(parameters)
    return _assemble(
        params, pose, wrench, point, geometric_jacobian_derivative, compliance_matrix_derivative,
        derivative=True)


def _assemble(params, pose, wrench, point, geometric_fn, compliance_fn, derivative=False):
    geometric, compliances, masses = params.geometric, params.compliances, params.masses
    parts = []
    if len(geometric):
        parts.append(geometric_fn(pose, geometric, point))
    if len(compliances):
        if wrench is None:
            wrench = Wrench.zero(pose.origins.shape[:-2])
        parts.append(compliance_fn(pose, wrench, compliances, point))
    if len(masses):
        joints = (pose.chain.n_joints,) if derivative else ()
        parts.append(np.zeros(pose.origins.shape[:-2] + joints + (3, len(masses))))
    if len(parts) == 1:
        return parts[0]
    # parameter_set orders geometric parameters before compliances and those before the masses,
    # so concatenation keeps order.
    shape = np.broadcast_shapes(*(part.shape[:-1] for part in parts))
    return np.concatenate([np.broadcast_to(part, shape + part.shape[-1:]) for part in parts], -1)
