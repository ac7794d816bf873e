"""The estimator's nonlinear model of the SMR position: nominal geometry, a deviation, joint springs.

For parameters X (geometric deviations and compliances), commanded joint angles q and a wrench w on
the SMR point, the model is the nominal pinocchio-derived chain with the geometric deviation of X,
standing where the virtual-joint springs (Wu et al. eq. 3, 4, 6) balance the wrench:

    q_e = q + Δθ + δ,    δ = k ⊙ τ(q_e, w),    τ = J(q_e)ᵀ w at the SMR [+ τ_c(q_e) - g(q_e)],

and p(X; q, w) is the SMR of the chain at q_e. With the arm's weight (``weight``,
:mod:`~testbed.estimator.arm_weight`) the springs hold the nominal gravity torques g of the links
and the tool and the compensator's nominal torque τ_c too, at the deviated chain: unloaded
experiments sag as well. The deflection δ is found by fixed-point iteration
to ``_TOLERANCE_RAD`` (the contraction factor is k ‖∂τ/∂q‖, about 1e-2 for the KR 270 at its rated
load, so a handful of sweeps suffice). MuJoCo's truth solves the same statics, which is why
identification without noise recovers the truth exactly rather than to first order.

A row may measure another target site of the tool than ``point`` (``target``, an index into
the chain's targets: a tool with several SMRs, docs/robot.md "Several targets"): its load then
acts on that target, and its position and Jacobian are that target's, the rows of each target
evaluated together.

Parameters outside the identified set are held at nominal: a geometric deviation of 0, a
compliance of 0 (a rigid joint) and a ``k_mass`` of 0 (the nominal masses). The identified
compliances are the only springs of the model; a joint's ``k_mass`` (the weight's sag beyond the
nominal masses', :mod:`~testbed.estimator.arm_weight`) adds δ_j = k_mass,j (-g_j) to its answer,

    δ = k ⊙ τ(q_e, w) + k_mass ⊙ (-g(q_e)),

so masses s times the nominal ones are the truth with k_mass = k (s - 1).

Everything is batched: values of shape (..., p) broadcast against configurations (..., n) and
wrenches (...,), e.g. (T, 1, p) estimates of T Monte-Carlo trials against a plan of m experiments.
Internal units: [mm], [rad], [N], [N*m], [rad/(N*m)] (a slide's coordinate in [m], its compliance in
[m/N]).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from testbed.errors import ConvergenceError, ParameterError
from testbed.estimator.arm_weight import ArmWeight
from testbed.estimator.elastostatic import joint_torques_Nm
from testbed.estimator.geometric_jacobian import (
    geometric_jacobian,
    point_jacobian,
    point_jacobian_derivative,
)
from testbed.estimator.measurement_frame import MeasurementFrame, apply_frame
from testbed.estimator.observation import observation_matrix
from testbed.estimator.serial_chain import MM_PER_M, ChainPose, SerialChain
from testbed.estimator.vectors import cross
from testbed.robot.parameters import Deviation, ParameterSet
from testbed.robot.robot_model import RobotModel
from testbed.robot.wrench import Wrench

_TOLERANCE_RAD = 1e-13  # largest change of the joint deflection between sweeps at convergence
_MAX_SWEEPS = 60


@dataclass(frozen=True)
class EstimatorModel:
    """The compensated model the estimator identifies and then uses to predict.

    Attributes:
        chain: The nominal chain, read from pinocchio's model of the robot file.
        parameters: The identified parameters, in the order of X.
        point: The tool point that is measured (``"smr"``).
        chunk: Configurations per numpy pass (a few thousand keep temporaries in cache).
        frame: The frame the measurements are in (nominal placement; default the base frame).
            Positions and Jacobians are in it, with the ``frame`` parameters' placement applied
            (:mod:`~testbed.estimator.measurement_frame`).
        weight: The arm's weight the joint springs hold besides the wrench, or None (the links
            weigh nothing, as in Wu et al.).
    """

    chain: SerialChain
    parameters: ParameterSet
    point: str = "smr"
    chunk: int = 4096
    frame: MeasurementFrame | None = None
    weight: ArmWeight | None = None

    @classmethod
    def nominal(cls, parameters, robot: RobotModel, point: str = "smr",
                frame: MeasurementFrame | None = None, weight: ArmWeight | None = None):
        """The model of the nominal robot file, for a parameter set (name, union or list)."""
        chain = SerialChain.from_robot(robot)
        return cls(chain, chain.parameters.parameter_set(parameters), point, frame=frame,
                   weight=weight)

    def __post_init__(self) -> None:
        object.__setattr__(self, "parameters", self.chain.parameters.parameter_set(self.parameters))
        if self.frame is None:
            object.__setattr__(self, "frame", MeasurementFrame.base())
        if self.weight is None and len(self.parameters.masses):
            raise ParameterError(
                f"the parameters {', '.join(self.parameters.masses.names)} say how the arm's "
                f"weight sags the joints beyond the nominal masses, but the model carries no "
                f"weight: give it the arm's weight ([model] gravity = true), or drop them")

    def predict_mm(self, values, q_rad, wrench: Wrench | None = None,
                   target: np.ndarray | None = None) -> np.ndarray:
        """Target positions p(X; q, w), shape (..., 3), in [mm], in the model's frame.

        Args:
            values: X, shape (..., p), each in its parameter's unit (lengths [mm], angles [rad],
                compliances [rad/(N*m)]).
            q_rad: Commanded joint values, shape (..., n), in [rad] ([m] for slides).
            wrench: Loads on the measured point, batch shape (...); None means unloaded.
            target: The target each row measures (and its load acts on), an index into
                ``chain.targets``, batch shape (...); None measures ``point`` everywhere.
        """
        return self._evaluate(values, q_rad, wrench, jacobian=False, target=target)[0]

    def predict_with_jacobian(self, values, q_rad, wrench: Wrench | None = None,
                              target: np.ndarray | None = None):
        """Positions and their exact derivative dp/dX, shapes (..., 3) and (..., 3, p), for the
        arguments of :meth:`predict_mm`.

        With the joint springs the derivative is not B(q, w) itself: a change of X also changes the
        deflection. Differentiating the equilibrium gives, with S = (I - K ∂τ/∂q)⁻¹ and the SMR's
        joint Jacobian P_q = [v_1 … v_n] at q_e:

        - offset θ_j: (P_q S)_j;  compliance k_j: (P_q S)_j τ_j;
        - a placement parameter x with geometric column J_x (``geometric_jacobian``):
          J_x + P_q S K ∂τ/∂x, where ∂τ/∂x is the change of the joint torques at fixed joint values
          (:func:`_torque_change`): for a translation of placement i, ∂τ_j/∂x = (ω_j × J_x)·F for
          the joints before it (it moves their lever arm) and 0 after it.

        With the arm's weight, ∂τ/∂q gains ∂(τ_c - g)/∂q and ∂τ/∂x the weight's change of lever
        arms (:meth:`ArmWeight.torque_change`). With ``k_mass`` the springs' answer δ gains
        k_mass ⊙ (-g): S = (I - ∂δ/∂q)⁻¹ with ∂δ/∂q = K ∂τ/∂q - K_mass ∂g/∂q, a ``k_mass,j`` has
        the column (P_q S)_j (-g_j), and the weight's change of lever arms enters through
        K + K_mass. Without springs (K = K_mass = 0) S = I and this is the observation matrix B at
        the deviated pose (with the weight's torques in its compliance and ``k_mass`` columns).
        """
        return self._evaluate(values, q_rad, wrench, jacobian=True, target=target)

    def _evaluate(self, values, q_rad, wrench, jacobian, target=None):
        values = np.asarray(values, dtype=float)
        p, n_joints = len(self.parameters), self.chain.n_joints
        if values.shape[-1:] != (p,):
            raise ParameterError(
                f"the model of {self.parameters.names} needs {p} values in the last axis, got "
                f"shape {values.shape}"
            )
        q = np.asarray(q_rad, dtype=float)
        w = np.zeros(q.shape[:-1] + (6,)) if wrench is None else wrench.as_array
        shapes = [values.shape[:-1], q.shape[:-1], w.shape[:-1]]
        if target is not None:
            target = np.asarray(target, dtype=int)
            shapes.append(target.shape)
        batch = np.broadcast_shapes(*shapes)
        n = int(np.prod(batch))
        values = np.broadcast_to(values, batch + (p,)).reshape(n, p)
        q = np.broadcast_to(q, batch + (n_joints,)).reshape(n, n_joints)
        w = np.broadcast_to(w, batch + (6,)).reshape(n, 6)
        if target is not None:
            target = np.broadcast_to(target, batch).reshape(n)
        positions = np.empty((n, 3))
        jac = np.empty((n, 3, p)) if jacobian else None
        for start in range(0, n, self.chunk):
            part = slice(start, start + self.chunk)
            for rows, point in self._points(None if target is None else target[part]):
                sub = part if target is None else np.arange(n)[part][rows]
                pose, tau, k, k_mass, load = self._equilibrium(values[sub], q[sub], w[sub], point)
                sub_jac = self._jacobian(pose, tau, k, k_mass, load, point) if jacobian else None
                positions[sub], sub_jac = apply_frame(self.frame, self.parameters, values[sub],
                                                      pose.point(point), sub_jac)
                if jacobian:
                    jac[sub] = sub_jac
        positions = positions.reshape(batch + (3,))
        return positions, (jac.reshape(batch + (3, p)) if jacobian else None)

    def _points(self, target: np.ndarray | None):
        """(rows, point) pairs covering a chunk: every row at ``point``, or the rows of each
        target index (into ``chain.targets``) at that target."""
        if target is None:
            return [(slice(None), self.point)]
        return [(target == t, self.chain.targets[t]) for t in np.unique(target).tolist()]

    def _equilibrium(self, values, q, w, point):
        """Solve the joint statics for flat batches; returns the pose, τ, the n k, the n
        ``k_mass`` and the load."""
        params = self.parameters
        deviation = None
        geometric = params.geometric_mask
        if geometric.any():
            deviation = Deviation(params.geometric, values[:, geometric])
        k, k_mass = np.zeros(q.shape), np.zeros(q.shape)
        for col, spec in enumerate(params.specs):
            if spec.kind == "compliance":
                k[:, spec.index] = values[:, col]
            elif spec.kind == "mass":
                k_mass[:, spec.index] = values[:, col]
        load = Wrench.from_array(w)
        delta = np.zeros_like(q)
        pose = self.chain.forward(q, deviation)
        if not (np.any(k) or np.any(k_mass)) or (load.is_zero and self.weight is None):
            return pose, self._torques(pose, load, point), k, k_mass, load
        for _ in range(_MAX_SWEEPS):
            new = self._deflection(pose, load, point, k, k_mass)
            change = np.max(np.abs(new - delta))
            delta = new
            pose = self.chain.forward(q + delta, deviation)
            if change < _TOLERANCE_RAD:
                return pose, self._torques(pose, load, point), k, k_mass, load
        raise ConvergenceError(
            f"the joint statics did not converge in {_MAX_SWEEPS} sweeps (last change {change:.2e} "
            f"rad): the compliances {k.max():.3g} rad/(N*m) times the load are too large for a "
            f"stable equilibrium; check the compliance values (µrad/(N*m) are 1e-6) and the loads"
        )

    def _deflection(self, pose: ChainPose, load: Wrench, point: str, k, k_mass) -> np.ndarray:
        """δ = k ⊙ τ + k_mass ⊙ (-g): the springs' answer to the torques at the pose."""
        delta = k * self._torques(pose, load, point)
        if self.weight is not None and np.any(k_mass):
            delta = delta + k_mass * self.weight.gravity_torques_Nm(pose)
        return delta

    def _torques(self, pose: ChainPose, load: Wrench, point: str) -> np.ndarray:
        """τ the springs hold: Jᵀw at the point, and the weight's τ_c - g when the model has it."""
        tau = joint_torques_Nm(pose, load, point)
        return tau if self.weight is None else tau + self.weight.torques_Nm(pose)

    def _jacobian(self, pose: ChainPose, tau, k, k_mass, load: Wrench, point: str):
        params = self.parameters
        if self.weight is None and (not np.any(k) or load.is_zero):
            return observation_matrix(pose, load, params, point)
        n_joints = self.chain.n_joints
        v, omega = point_jacobian(pose, point)  # (n, n_joints, 3)
        dv, dw = point_jacobian_derivative(pose, point)  # (n, n_joints[k], n_joints[j], 3)
        force, moment = load.force_N, load.moment_Nm
        # dtau[n, k, j] = ∂τ_j/∂q_k (forces in N on lever arms in mm: /1000 for N*m)
        dtau = (np.einsum("nkjc,nc->nkj", dv, force) / 1000.0
                + np.einsum("nkjc,nc->nkj", dw, moment))
        weight_torque = None  # -g, the part of the weight the k_mass answer
        if self.weight is not None:
            dtau = dtau + np.swapaxes(self.weight.torques_derivative(pose), -1, -2)
            weight_torque = self.weight.gravity_torques_Nm(pose)
        system = np.eye(n_joints) - k[:, :, None] * np.swapaxes(dtau, -1, -2)  # I - ∂δ/∂q
        if weight_torque is not None and np.any(k_mass):
            system = system - k_mass[:, :, None] * self.weight.gravity_torques_derivative(pose)
        # G = P_q S, from Sᵀ P_qᵀ = Gᵀ: solve (I - ∂δ/∂q)ᵀ Gᵀ = P_qᵀ = v
        g = np.swapaxes(np.linalg.solve(np.swapaxes(system, -1, -2), v), -1, -2)  # (n, 3, n_joints)
        geometric = params.geometric
        direct = geometric_jacobian(pose, geometric, point) if len(geometric) else None
        columns, geometric_col = [], 0
        for spec in params.specs:
            if spec.kind == "compliance":
                columns.append(g[:, :, spec.index] * tau[:, spec.index, None])
                continue
            if spec.kind == "mass":
                columns.append(g[:, :, spec.index] * weight_torque[:, spec.index, None])
                continue
            if spec.kind == "offset":
                # an offset moves the joint itself: the springs answer as to any joint motion
                scale = MM_PER_M if self.chain.prismatic[spec.index] else 1.0
                columns.append(g[:, :, spec.index] if scale == 1.0 else g[:, :, spec.index] / scale)
            else:
                dtau_dx = _torque_change(pose, spec, direct[:, :, geometric_col], v, omega, load)
                ddelta_dx = k * dtau_dx
                if self.weight is not None:
                    change = self.weight.torque_change(pose, spec)  # the weight's: -∂g/∂x
                    ddelta_dx = ddelta_dx + (k + k_mass) * change
                columns.append(direct[:, :, geometric_col] + np.einsum("nij,nj->ni", g, ddelta_dx))
            geometric_col += 1
        return np.stack(columns, axis=-1)


def _torque_change(pose: ChainPose, spec, moved: np.ndarray, v, omega, load: Wrench):
    """∂τ_j/∂x of a placement parameter x at fixed joint values, shape (n, n_joints).

    ``moved`` is ∂p/∂x at fixed joints (the geometric column). A translation of placement i
    moves the point for the joints before i (their lever arms change by ω_j × ∂p/∂x) and nothing
    for the others. A rotation of joint i's placement about ρ also turns every joint from i on
    with the point: their columns turn, ∂v_j = ρ × v_j and ∂ω_j = ρ × ω_j.
    """
    force, moment = load.force_N, load.moment_Nm
    before = np.arange(pose.chain.n_joints) < spec.index
    dtau = np.einsum("njc,nc->nj", cross(omega, moved[:, None, :]), force) / 1000.0 * before
    if spec.kind == "rotation":
        rho = pose.turn_direction(spec.index, spec.axis)[:, None, :]
        after = (np.einsum("njc,nc->nj", cross(rho, v), force) / 1000.0
                 + np.einsum("njc,nc->nj", cross(rho, omega), moment))
        dtau = dtau + after * ~before
    return dtau
