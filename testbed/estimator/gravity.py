"""Generalised gravity torques g(q) of the estimator's chain and their derivative, batched.

The links' masses and centres of mass are read once from pinocchio's model of the robot file
(each joint's inertia: its body and every body fixed to it without a joint), as
:mod:`testbed.estimator.serial_chain` reads the kinematics; to them come the calibration tool, a
point mass fixed in the tool frame that replaces the file's tool body
(:class:`~testbed.robot.tool_mass.ToolMass`), and optionally a payload, a point mass at the SMR.

Sign convention: g is the torque the joints must **hold** against gravity (pinocchio's
``computeGeneralizedGravity``, MuJoCo's ``qfrc_bias`` at rest); gravity itself applies -g.

With γ the gravity vector, M_j the mass joint j carries (its body, every body after it and the
point masses) and S_j the first moment Σ m c of those masses, joint j's mass moment is

    e_j = ω_j × (S_j - M_j o_j)   (a hinge through o_j about ω_j; [kg*mm])
    e_j = 1000 M_j a_j            (a slide along a_j; [kg*mm/m])

and ``g_j = -γ·e_j / 1000`` [N*m] ([N] for a slide). The masses after j move rigidly with every
joint k: turning k turns e_j (k <= j) or adds ω_j × e_k (k > j), so

    ∂g_j/∂q_k = -γ·(w_min × e_max) / 1000,   min/max of (j, k),

with w the angular part of a joint's motion (ω for a hinge, 0 for a slide): symmetric, as the
Hessian of the potential energy must be. Positions in [mm], masses in [kg], γ in [m/s^2].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from testbed.estimator.serial_chain import MM_PER_M, ChainPose
from testbed.estimator.vectors import cross
from testbed.robot.robot_model import RobotModel
from testbed.robot.tool_mass import ToolMass, check_tool_body


@dataclass(frozen=True, eq=False)  # holds arrays
class GravityModel:
    """The masses of a chain and the gravity they weigh in.

    Attributes:
        link_mass_kg: Shape (n,), the mass each joint's body carries, fixed bodies included (the
            tool body excluded when :attr:`tool` replaces it), in [kg].
        link_com_mm: Shape (n, 3), each such mass's centre in its joint's frame, in [mm].
        tool: The tool's point mass in the tool frame, or None (the file's tool body, part of the
            last link's mass).
        gravity_m_per_s2: Shape (3,), the gravity vector in the base frame, in [m/s^2].
    """

    link_mass_kg: np.ndarray
    link_com_mm: np.ndarray
    tool: ToolMass | None
    gravity_m_per_s2: np.ndarray

    @classmethod
    def from_robot(cls, robot: RobotModel, tool: ToolMass | None = None) -> GravityModel:
        """The nominal masses of a robot: pinocchio's reading of its file, and the tool."""
        return cls.from_pinocchio(robot.pinocchio_model(), robot, tool)

    @classmethod
    def from_pinocchio(cls, model, robot: RobotModel, tool: ToolMass | None = None):
        """Read the masses of a pinocchio model of the robot's file (joints 1 … n in a chain)."""
        n = robot.n_joints
        mass = np.array([model.inertias[j].mass for j in range(1, n + 1)])
        moment = np.array([model.inertias[j].mass * np.array(model.inertias[j].lever)
                           for j in range(1, n + 1)])
        if tool is not None:  # the tool replaces the file's tool body
            check_tool_body(robot)
            fixed = model.frames[model.frames[model.getFrameId(robot.tool_body)].parentFrame]
            placement, body = fixed.placement, fixed.inertia
            mass[-1] -= body.mass
            moment[-1] -= body.mass * (placement.rotation @ body.lever + placement.translation)
        # a last link that is all tool is left with a rounding error's mass and no centre
        com = np.divide(moment, mass[:, None], out=np.zeros_like(moment),
                        where=mass[:, None] > 1e-12 * mass.max())
        return cls(np.maximum(mass, 0.0), MM_PER_M * com, tool,
                   np.array(model.gravity.linear, dtype=float))

    def holding_torques_Nm(self, pose: ChainPose, payload_kg=None) -> np.ndarray:
        """g(q): the torques the joints hold against gravity, shape (..., n), in [N*m] ([N]).

        Args:
            pose: The chain evaluated at the configurations (with a deviation, if any).
            payload_kg: Optional payload at the SMR, in [kg], broadcasting against the batch.
        """
        _, moments = self._mass_moments(pose, payload_kg)
        return -(moments @ self.gravity_m_per_s2) / MM_PER_M

    def holding_torques_derivative(self, pose: ChainPose, payload_kg=None) -> np.ndarray:
        """∂g/∂q, shape (..., n, n), entry [..., j, k] = ∂g_j/∂q_k, in [N*m/rad] (per [m], [N])."""
        angular, moments = self._mass_moments(pose, payload_kg)
        # t[a, b] = γ·(w_a × e_b) = (γ × w_a)·e_b
        t = cross(self.gravity_m_per_s2, angular) @ np.swapaxes(moments, -1, -2)
        n = t.shape[-1]
        upper = np.arange(n)[:, None] <= np.arange(n)[None, :]
        return -np.where(upper, t, np.swapaxes(t, -1, -2)) / MM_PER_M

    def holding_torques_change(self, pose: ChainPose, spec, payload_kg=None) -> np.ndarray:
        """∂g/∂x of a geometric parameter x at fixed joint values, shape (..., n), in [N*m] per
        [mm] or [rad] of x.

        A parameter of placement i moves what placement i carries (M_i, S_i: its links and the
        point masses) rigidly, a translation by d (``shift_direction``) or a turn about ρ
        (``turn_direction``) through o_i. The joints before i hold the moved masses,
        ∂e_j = w_j × ∂S_i with ∂S_i = M_i d or ρ × (S_i - M_i o_i); the joints from i on move with
        them, so their e_j turn, ∂e_j = ρ × e_j (nothing for a translation). Zero offsets are
        joint values, and the base frame's placement moves nothing that weighs: 0.
        """
        n = pose.chain.n_joints
        angular, moments = self._mass_moments(pose, payload_kg)
        if spec.kind not in ("length", "rotation") or spec.index > n + 1:
            return np.zeros(moments.shape[:-1])  # a further target site carries no mass
        mass, first = self._carried(pose, payload_kg)
        i = spec.index
        before = (np.arange(n) < i)[:, None]
        if spec.kind == "length":
            moved = mass[..., i, None] * pose.shift_direction(i, spec.axis)
            change = cross(angular, moved[..., None, :]) * before
        else:
            rho = pose.turn_direction(i, spec.axis)
            moved = cross(rho, first[..., i, :] - mass[..., i, None] * pose.origins[..., i, :])
            change = np.where(before, cross(angular, moved[..., None, :]),
                              cross(rho[..., None, :], moments))
        return -(change @ self.gravity_m_per_s2) / MM_PER_M

    def _carried(self, pose: ChainPose, payload_kg):
        """(M, S): the mass each placement 0 … n+1 carries, shape (..., n+2) [kg], and its first
        moment Σ m c, shape (..., n+2, 3) [kg*mm]: placement j <= n-1 carries joint j's link and
        everything after it, the tool frame's (n) the point masses, the SMR's (n+1) the payload.
        Without a payload, kept with the pose: g, ∂g/∂q and every parameter's ∂g/∂x need it."""
        if payload_kg is None:
            return pose.derived(("gravity carried", self), lambda: self._carried_by(pose, None))
        return self._carried_by(pose, payload_kg)

    def _carried_by(self, pose: ChainPose, payload_kg):
        slides = pose.chain.prismatic
        body_origins = pose.origins
        if slides.any():  # a slide's body has moved along its axis from the joint frame's origin
            body_origins = body_origins + np.where(
                slides[:, None], MM_PER_M * pose.joint_values[..., None] * pose.axes, 0.0)
        com = body_origins + np.einsum("...jab,jb->...ja", pose.rotations, self.link_com_mm)
        batch = com.shape[:-2]
        points = [(np.zeros(batch), np.zeros(batch + (3,)))] * 2  # the tool frame's, the SMR's
        if self.tool is not None:
            points[0] = (np.full(batch, self.tool.mass_kg), self.tool.mass_kg * (
                pose.tool_origin + pose.tool_rotation @ np.asarray(self.tool.position_mm)))
        if payload_kg is not None:
            payload = np.broadcast_to(np.asarray(payload_kg, dtype=float), batch)
            points[1] = (payload, payload[..., None] * pose.point("smr"))
        point_mass = np.stack([points[0][0] + points[1][0], points[1][0]], axis=-1)
        point_first = np.stack([points[0][1] + points[1][1], points[1][1]], axis=-2)
        link_first = np.cumsum((self.link_mass_kg[:, None] * com)[..., ::-1, :], axis=-2)[..., ::-1, :]
        link_mass = np.cumsum(self.link_mass_kg[::-1])[::-1]
        mass = np.concatenate([link_mass + point_mass[..., :1], point_mass], axis=-1)
        first = np.concatenate([link_first + point_first[..., :1, :], point_first], axis=-2)
        return mass, first

    def _mass_moments(self, pose: ChainPose, payload_kg):
        """(w, e): the joints' angular motion (..., n, 3) and mass moments e_j (..., n, 3); kept
        with the pose without a payload."""
        if payload_kg is None:
            return pose.derived(("gravity moments", self), lambda: self._moments_of(pose, None))
        return self._moments_of(pose, payload_kg)

    def _moments_of(self, pose: ChainPose, payload_kg):
        n = pose.chain.n_joints
        mass, first = self._carried(pose, payload_kg)
        carried = mass[..., :n, None]
        moments = cross(pose.axes, first[..., :n, :] - carried * pose.origins)
        angular = pose.axes.view()  # a view: keeping it read-only leaves the pose's own writable
        slides = pose.chain.prismatic
        if slides.any():
            moments = np.where(slides[:, None], MM_PER_M * carried * pose.axes, moments)
            angular = np.where(slides[:, None], 0.0, pose.axes)
        return angular, moments
