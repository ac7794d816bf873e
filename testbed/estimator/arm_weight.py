"""The joint torques of the arm's own weight and of its weight compensator, for the estimator.

In the cell (docs/cell.md, "Gravity", "Weight compensator", "Calibration tool mass") the joints
hold, besides the external wrench, the weight of the links, of the calibration tool and the pull of
the A2 compensator. Their torque on the joints, in the sign of ``Jᵀw`` (what acts on the joint),

    τ_w(q) = τ_c(q) - g(q),

with g the torque the joints hold against gravity (:mod:`testbed.estimator.gravity`: the links'
nominal masses from pinocchio's reading of the model file, the tool as a point mass) and τ_c the
compensator's nominal law on the joint's true angle (:mod:`testbed.robot.compensator`), is what
the joint springs of :mod:`~testbed.estimator.estimator_model` answer together with ``Jᵀw``. Only
nominal masses and the nominal compensator enter: the truth's stay on its side.

A hung mass is no payload here: at rest its weight is the vertical force at the SMR that an
experiment's wrench already gives.

The compliance columns of B gain A(q, weight) = [v_j τ_w,j] (:meth:`ArmWeight.observation_columns`),
so that B(q, w) = B_load(q, w) + A_w(q): for the planners, whose load is F times a unit wrench u,
B(q, F) = [J, F A(q, u) + A_w(q), G(q)] and dB/dF = [0, A(q, u), 0].

The masses need not be right. Gravity is linear in them, so masses s times the nominal ones hold
s g, and joint j's spring deflects by k_j (Jᵀw + τ_c - g)_j - k_j (s - 1) g_j: the data see the
product ``j.k_mass`` = k_j (s - 1) (kind ``mass``, :mod:`testbed.robot.parameter_names`), whose
column G(q) = [-v_j g_j] is linear and known at nominal, so the criterion and the planners see
it as they see a compliance's. External loads do not scale with the masses: they tell k_j from
k_j (s - 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from testbed.estimator.geometric_jacobian import point_jacobian, point_jacobian_derivative
from testbed.estimator.gravity import GravityModel
from testbed.estimator.serial_chain import ChainPose
from testbed.robot.compensator import KR270_SHARE, WeightCompensator, robot_compensator
from testbed.robot.robot_model import RobotModel
from testbed.robot.tool_mass import CALIBRATION_TOOL_KG, calibration_tool
from testbed.scenario.model_spec import ModelSpec


@dataclass(frozen=True, eq=False)  # holds arrays
class ArmWeight:
    """The weight the estimator's joint statics carry.

    Attributes:
        gravity: The chain's nominal masses and the tool's.
        compensator: The nominal weight compensator, or None.
    """

    gravity: GravityModel
    compensator: WeightCompensator | None = None

    @classmethod
    def nominal(cls, robot: RobotModel, tool_mass_kg: float = CALIBRATION_TOOL_KG,
                compensator_share: float = KR270_SHARE) -> ArmWeight:
        """The robot file's masses, the calibration tool and the robot's compensator."""
        tool = calibration_tool(robot, tool_mass_kg)
        return cls(GravityModel.from_robot(robot, tool), robot_compensator(robot, compensator_share))

    @classmethod
    def of(cls, spec: ModelSpec, robot: RobotModel) -> ArmWeight | None:
        """The weight a scenario's ``[model]`` asks for; None without gravity."""
        if not spec.gravity:
            return None
        return cls.nominal(robot, spec.tool_mass_kg, spec.compensator_share)

    def torques_Nm(self, pose: ChainPose) -> np.ndarray:
        """τ_w at the pose's joint values (true angles), shape (..., n), in [N*m] ([N])."""
        tau = -self.gravity.holding_torques_Nm(pose)
        if self.compensator is not None:
            tau = tau + self.compensator.joint_torques_Nm(pose.joint_values)
        return tau

    def torques_derivative(self, pose: ChainPose) -> np.ndarray:
        """∂τ_w/∂q, shape (..., n, n), entry [..., j, k] = ∂τ_j/∂q_k, in [N*m/rad]."""
        d = -self.gravity.holding_torques_derivative(pose)
        if self.compensator is not None:
            d = d + self.compensator.joint_torques_derivative(pose.joint_values)
        return d

    def gravity_torques_Nm(self, pose: ChainPose) -> np.ndarray:
        """-g: the links' and the tool's weight on the joints at the pose (the part of τ_w a
        mass error scales), shape (..., n), in [N*m] ([N])."""
        return -self.gravity.holding_torques_Nm(pose)

    def gravity_torques_derivative(self, pose: ChainPose) -> np.ndarray:
        """∂(-g)/∂q, shape (..., n, n), entry [..., j, k] = ∂(-g_j)/∂q_k, in [N*m/rad]."""
        return -self.gravity.holding_torques_derivative(pose)

    def torque_change(self, pose: ChainPose, spec) -> np.ndarray:
        """∂τ_w/∂x of a geometric parameter at fixed joint values, shape (..., n): the weight's
        lever arms change with the placements (the compensator acts on a joint value alone)."""
        return -self.gravity.holding_torques_change(pose, spec)

    def observation_columns(self, pose: ChainPose, parameters, point: str = "smr") -> np.ndarray:
        """What the weight adds to B: v_j τ_w,j in the compliance columns, -v_j g_j in the
        ``k_mass`` ones, 0 in the geometric ones, shape (..., 3, p), in [mm per rad/(N*m)]."""
        params = pose.chain.parameters.parameter_set(parameters)
        v, _ = point_jacobian(pose, point)
        torques = {"compliance": self.torques_Nm(pose), "mass": self.gravity_torques_Nm(pose)}
        out = np.zeros(v.shape[:-2] + (3, len(params)))
        for col, spec in enumerate(params.specs):
            if spec.kind in torques:
                out[..., col] = v[..., spec.index, :] * torques[spec.kind][..., spec.index, None]
        return out

    def observation_columns_derivative(self, pose: ChainPose, parameters,
                                       point: str = "smr") -> np.ndarray:
        """d(:meth:`observation_columns`)/dq, shape (..., n, 3, p): entry [..., k, :, c] is
        ∂(v_j τ_w,j)/∂q_k = (∂v_j/∂q_k) τ_w,j + v_j ∂τ_w,j/∂q_k for column c of compliance j,
        and the same with -g_j for a ``k_mass``."""
        params = pose.chain.parameters.parameter_set(parameters)
        v, _ = point_jacobian(pose, point)
        dv, _ = point_jacobian_derivative(pose, point)  # [..., k, j, :]
        # the torque of each kind and its derivative, dtau[..., j, k] = ∂τ_j/∂q_k
        torques = {"compliance": (self.torques_Nm(pose), self.torques_derivative(pose)),
                   "mass": (self.gravity_torques_Nm(pose), self.gravity_torques_derivative(pose))}
        out = np.zeros(dv.shape[:-2] + (3, len(params)))
        for col, spec in enumerate(params.specs):
            if spec.kind in torques:
                j, (tau, dtau) = spec.index, torques[spec.kind]
                out[..., col] = (dv[..., :, j, :] * tau[..., j, None, None]
                                 + v[..., None, j, :] * dtau[..., j, :, None])
        return out
