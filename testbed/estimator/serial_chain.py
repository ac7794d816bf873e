"""Batched forward kinematics of the estimator's serial chain, read from pinocchio's model.

pinocchio evaluates one configuration per call; calibration planning needs millions. This module
reads the chain once from a pinocchio model (joint placements, axes, the tool frame and the tool
points) and evaluates it with numpy over any leading batch shape, for n hinge and slide joints.
Nothing here is a second copy of the geometry: a chain is only ever built from a pinocchio model,
and the tests check it against pinocchio's own ``framesForwardKinematics``.

A deviation (:class:`~testbed.robot.parameters.Deviation`) enters as both engines apply it
(:mod:`testbed.robot.perturbation`): placement i becomes ``(t_i + S_i Δt_i, P_i Rot(u_i, α_i)
Rot(v_i, β_i))`` with S_i the frame of its translation parameters, the joint value gains its zero
offset, and each target site moves by its shift in the tool frame.

Internal units: positions in [mm], angles in [rad], slide coordinates in [m] (as pinocchio's q).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from testbed.errors import ModelFileError
from testbed.robot.parameters import Deviation, ParameterSpace
from testbed.robot.pinocchio_model import pinocchio_joint_axis
from testbed.robot.robot_model import SMR_SITE, RobotModel

MM_PER_M = 1000.0


def _skew(v: np.ndarray) -> np.ndarray:
    """The matrix of v × ·, shape (..., 3, 3)."""
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return out


def _rotation_about(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rot(axis, angle) by Rodrigues' formula for a unit axis (3,), angles (...,): (..., 3, 3)."""
    k = _skew(axis)
    s, c = np.sin(angle)[..., None, None], np.cos(angle)[..., None, None]
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def _rotate_about(rotation: np.ndarray, axis: np.ndarray, s: np.ndarray, c: np.ndarray):
    """``rotation @ Rot(axis, angle)`` given sin and cos of the angle, batched.

    Industrial arms turn about coordinate axes of their link frames, where the product only mixes
    two columns; that path is several times faster than a batched 3x3 product.
    """
    aligned = np.flatnonzero(np.abs(axis) == 1.0)
    if aligned.size == 1:
        i = int(aligned[0])
        s = s * axis[i]
        u, v = (i + 1) % 3, (i + 2) % 3
        col_u, col_v = rotation[..., :, u], rotation[..., :, v]
        out = np.empty(np.broadcast_shapes(rotation.shape, s.shape + (3, 3)))
        out[..., :, i] = rotation[..., :, i]
        out[..., :, u] = c[..., None] * col_u + s[..., None] * col_v
        out[..., :, v] = c[..., None] * col_v - s[..., None] * col_u
        return out
    k = _skew(axis)
    local = np.eye(3) + s[..., None, None] * k + (1.0 - c[..., None, None]) * (k @ k)
    return rotation @ local


@dataclass(frozen=True, eq=False)  # holds arrays
class SerialChain:
    """A chain of n hinge and slide joints with a tool frame and named points on the tool.

    Attributes:
        placement_rotation: Shape (n+1, 3, 3): rotation of each joint frame in its parent joint's
            frame at zero joint value (0 … n-1), and of the tool frame in the last joint's (n).
        placement_translation_mm: Shape (n+1, 3): the matching origins, in [mm].
        axes: Shape (n, 3): each joint's unit axis in its own frame.
        prismatic: Shape (n,): whether each joint slides.
        shift_rotations: Shape (n+1, 3, 3): the frame of each placement's translation parameters
            in its parent joint's frame (:attr:`~testbed.robot.robot_model.RobotModel.shift_rotations`).
        points_mm: Named points in the tool frame, in [mm]: the target sites (``"smr"``, and
            ``"smr_<name>"`` for a tool with several), and ``"flange"`` when the file has an
            ``attachment_site``.
        targets: The target sites, ``smr`` first (placements n+1 …).
        parameters: The robot's parameter space (the meaning of a deviation's values).
    """

    placement_rotation: np.ndarray
    placement_translation_mm: np.ndarray
    axes: np.ndarray
    prismatic: np.ndarray
    shift_rotations: np.ndarray
    points_mm: dict
    parameters: ParameterSpace
    targets: tuple[str, ...] = (SMR_SITE,)

    @classmethod
    def from_robot(cls, robot: RobotModel) -> SerialChain:
        """The nominal chain of a robot: pinocchio's reading of its file."""
        return cls.from_pinocchio(robot.pinocchio_model(), robot)

    @classmethod
    def from_pinocchio(cls, model, robot: RobotModel) -> SerialChain:
        """Read the chain of a pinocchio model built from the robot's MJCF file (or a perturbed
        copy of it); ``robot`` names the frames."""
        n = robot.n_joints
        if model.njoints != n + 1 or list(model.parents)[1:] != list(range(n)):
            raise ModelFileError(f"the estimator expects a serial chain of {n} joints")
        rotations, translations, axes = [], [], []
        for j in range(1, n + 1):
            placement = model.jointPlacements[j]
            rotations.append(np.array(placement.rotation))
            translations.append(MM_PER_M * np.array(placement.translation))
            axis = pinocchio_joint_axis(model, j)
            axes.append(axis / np.linalg.norm(axis))
        tool = _frame_placement(model, robot.tool_body, n)
        rotations.append(np.array(tool.rotation))
        translations.append(MM_PER_M * np.array(tool.translation))
        points = {target: MM_PER_M * np.array(tool.actInv(_frame_placement(model, target, n))
                                               .translation) for target in robot.targets}
        if robot.flange_site:
            flange = tool.actInv(_frame_placement(model, robot.flange_site, n))
            points["flange"] = MM_PER_M * np.array(flange.translation)
        return cls(np.array(rotations), np.array(translations), np.array(axes),
                   robot.prismatic.copy(), robot.shift_rotations.copy(), points, robot.parameters,
                   robot.targets)

    @property
    def n_joints(self) -> int:
        return len(self.axes)

    @functools.cached_property
    def _identity_placement(self) -> tuple[bool, ...]:
        return tuple(bool(np.array_equal(r, np.eye(3))) for r in self.placement_rotation[:-1])

    @functools.cached_property
    def shifts_are_identity(self) -> bool:
        return bool(np.array_equal(self.shift_rotations, np.broadcast_to(np.eye(3),
                                                                          self.shift_rotations.shape)))

    def forward(self, q_rad: np.ndarray, deviation: Deviation | None = None) -> ChainPose:
        """Evaluate the chain.

        Args:
            q_rad: Commanded joint values, shape (..., n), in [rad] ([m] for slides).
            deviation: Optional geometric deviation whose leading axes broadcast against those of
                ``q_rad``.

        Returns:
            The pose of every joint frame and of the tool frame.
        """
        q = np.asarray(q_rad, dtype=float)
        n = self.n_joints
        translations, turns, target_shifts = self.placement_translation_mm, None, None
        if deviation is not None:
            q = q + deviation.joint_offsets()
            shifts = deviation.placement_shifts_mm()
            placed = shifts[..., : n + 1, :]
            if not self.shifts_are_identity:
                placed = np.einsum("pij,...pj->...pi", self.shift_rotations, placed)
            translations = translations + placed
            if deviation.has("rotation"):
                turns = self._turns(deviation)
            if np.any(shifts[..., n + 1:, :]):
                target_shifts = shifts[..., n + 1:, :]
        batch = q.shape[:-1]
        translations = np.broadcast_to(translations, batch + (n + 1, 3))
        s, c = np.sin(q), np.cos(q)
        rotations = np.empty(batch + (n, 3, 3))
        origins = np.empty(batch + (n, 3))
        axes_world = np.empty(batch + (n, 3))
        rotation = np.broadcast_to(np.eye(3), batch + (3, 3))
        origin = np.zeros(batch + (3,))
        for j in range(n):
            origin = origin + np.einsum("...ij,...j->...i", rotation, translations[..., j, :])
            if not self._identity_placement[j]:
                rotation = rotation @ self.placement_rotation[j]
            if turns is not None and turns[j] is not None:
                rotation = rotation @ turns[j]
            origins[..., j, :] = origin
            if self.prismatic[j]:
                axis = rotation @ self.axes[j]
                origin = origin + (MM_PER_M * q[..., j, None]) * axis
            else:
                rotation = _rotate_about(rotation, self.axes[j], s[..., j], c[..., j])
                axis = rotation @ self.axes[j]
            rotations[..., j, :, :] = rotation
            axes_world[..., j, :] = axis
        tool_origin = origin + np.einsum("...ij,...j->...i", rotation, translations[..., n, :])
        tool_rotation = rotation @ self.placement_rotation[n]
        angles = None if turns is None else deviation.placement_rotations_rad()
        return ChainPose(self, rotations, origins, axes_world, tool_rotation, tool_origin,
                         target_shifts, angles, q)

    def _turns(self, deviation: Deviation) -> list[np.ndarray | None]:
        """Rot(u_j, α_j) Rot(v_j, β_j) of each joint's placement (None where both are zero)."""
        angles = deviation.placement_rotations_rad()
        rotation_axes = self.parameters.rotation_axes
        turns: list[np.ndarray | None] = []
        for j in range(self.n_joints):
            if not np.any(angles[..., j, :]):
                turns.append(None)
                continue
            turns.append(_rotation_about(rotation_axes[j, 0], angles[..., j, 0])
                         @ _rotation_about(rotation_axes[j, 1], angles[..., j, 1]))
        return turns

    def position(self, q_rad: np.ndarray, point: str = "smr", deviation: Deviation | None = None):
        """Position of a tool point, shape (..., 3), in [mm]."""
        return self.forward(q_rad, deviation).point(point)


@dataclass(frozen=True)
class ChainPose:
    """The chain evaluated at a batch of configurations (all positions in [mm]).

    Attributes:
        chain: The chain evaluated.
        rotations: Shape (..., n, 3, 3), each joint's frame in the base frame, after its motion.
        origins: Shape (..., n, 3), each joint frame's origin (a slide's before it slides).
        axes: Shape (..., n, 3), each joint's axis in the base frame.
        tool_rotation: Shape (..., 3, 3).
        tool_origin: Shape (..., 3).
        target_shifts_mm: Shape (..., T, 3), the deviation's shift of each target site in the tool
            frame (``chain.targets``' order), or None.
        turn_angles: Shape (..., n, 2), the deviation's placement rotations [rad], or None.
        joint_values: Shape (..., n), the values the joints turned (slid) by: the commanded ones
            plus the deviation's zero offsets, in [rad] ([m] for slides); None if not given.
    """

    chain: SerialChain
    rotations: np.ndarray
    origins: np.ndarray
    axes: np.ndarray
    tool_rotation: np.ndarray
    tool_origin: np.ndarray
    target_shifts_mm: np.ndarray | None = None
    turn_angles: np.ndarray | None = None
    joint_values: np.ndarray | None = None

    def point(self, name: str = "smr") -> np.ndarray:
        """Base-frame position of a named tool point, shape (..., 3), in [mm]."""
        local = self.chain.points_mm[name]
        if self.target_shifts_mm is not None and name in self.chain.targets:
            shift = self.target_shifts_mm[..., self.chain.targets.index(name), :]
            return self.tool_origin + np.einsum("...ij,...j->...i", self.tool_rotation,
                                                local + shift)
        return self.tool_origin + np.einsum("...ij,j->...i", self.tool_rotation, local)

    def placement_parent_rotation(self, placement: int) -> np.ndarray:
        """Rotation of the joint frame placement 0 … n is expressed in, shape (..., 3, 3)
        (placements n+1 …, the target sites: the tool frame)."""
        n = self.chain.n_joints
        if placement == 0:
            return np.broadcast_to(np.eye(3), self.origins.shape[:-2] + (3, 3))
        if placement > n:
            return self.tool_rotation
        return self.rotations[..., placement - 1, :, :]

    def shift_direction(self, placement: int, axis: int) -> np.ndarray:
        """Base-frame direction a translation parameter moves its placement, shape (..., 3)."""
        frame = self.placement_parent_rotation(placement)
        if placement <= self.chain.n_joints and not self.chain.shifts_are_identity:
            return frame @ self.chain.shift_rotations[placement][:, axis]
        return frame[..., :, axis]

    def turn_direction(self, joint: int, which: int) -> np.ndarray:
        """Base-frame axis of a joint's placement rotation parameter, shape (..., 3).

        The first rotation turns about u in the placement's frame, the second about v after the
        first: ``Rot(u, α) v = cos α v + sin α (u × v)``.
        """
        frame = self.placement_parent_rotation(joint) @ self.chain.placement_rotation[joint]
        u, v = self.chain.parameters.rotation_axes[joint]
        if which == 0:
            return frame @ u
        if self.turn_angles is None:
            return frame @ v
        alpha = self.turn_angles[..., joint, 0, None]
        return np.einsum("...ij,...j->...i", frame, np.cos(alpha) * v + np.sin(alpha) * np.cross(u, v))


def _frame_placement(model, name: str, last_joint: int):
    if not model.existFrame(name):
        raise ModelFileError(f"the pinocchio model has no frame '{name}'")
    frame = model.frames[model.getFrameId(name)]
    if frame.parentJoint != last_joint:
        raise ModelFileError(f"frame '{name}' must be carried by the last joint")
    return frame.placement
