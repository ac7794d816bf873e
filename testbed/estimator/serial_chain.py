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
from dataclasses import dataclass, field

import numpy as np

from testbed.errors import ModelFileError
from testbed.estimator.vectors import cross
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


def _turned_columns(columns: np.ndarray, local: np.ndarray) -> np.ndarray:
    """The columns of ``R @ local`` from R's columns, both batch-last: ``columns[k]`` is column k of
    R, shape (3, 3, N); ``local`` (3, 3) or (3, 3, N). A constant ``local`` is one small matrix
    product over the whole batch; a batched one, nine products of rows."""
    if local.ndim == 2:
        return (local.T @ columns.reshape(3, -1)).reshape(columns.shape)
    return np.stack([sum(local[l, k] * columns[l] for l in range(3)) for k in range(3)])


def _hinge_turn(columns: np.ndarray, axis: np.ndarray, aligned, s: np.ndarray, c: np.ndarray,
                out: np.ndarray) -> np.ndarray:
    """The columns of ``R @ Rot(axis, angle)`` given sin and cos of the angles (N,), batch-last,
    written to ``out`` (3, 3, N) and returned.

    Industrial arms turn about coordinate axes of their link frames (``aligned``: the axis' index
    and sign, else None), where the product only mixes two columns; any other axis goes through
    Rodrigues' formula.
    """
    if aligned is not None:
        i, sign = aligned
        u, v = (i + 1) % 3, (i + 2) % 3
        s = s if sign > 0 else -s
        out[i] = columns[i]
        np.multiply(c, columns[u], out=out[u])
        out[u] += s * columns[v]
        np.multiply(c, columns[v], out=out[v])
        out[v] -= s * columns[u]
        return out
    k = _skew(axis)
    local = (np.eye(3)[..., None] + s * k[..., None] + (1.0 - c) * (k @ k)[..., None])
    out[...] = _turned_columns(columns, local)
    return out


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
    def _aligned_axes(self) -> tuple:
        """Each joint's axis as (index, sign) where it is a coordinate axis, else None."""
        aligned = []
        for axis in self.axes:
            hits = np.flatnonzero(np.abs(axis) == 1.0)
            aligned.append((int(hits[0]), float(axis[hits[0]])) if hits.size == 1 else None)
        return tuple(aligned)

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
        # batch-last inside the loop: every step is a product of (3, N) rows or one small matrix
        # product over the batch, not a batched 3x3 product per configuration
        q_last = np.moveaxis(q, -1, 0).reshape(n, -1)
        size = q_last.shape[1]
        s, c = np.sin(q_last), np.cos(q_last)
        if translations.ndim > 2:
            translations = np.broadcast_to(translations, batch + (n + 1, 3))
            translations = np.moveaxis(translations.reshape(size, n + 1, 3), 0, -1)
        columns = np.broadcast_to(np.eye(3)[..., None], (3, 3, size))  # columns[k]: column k
        origin = np.zeros((3, size))
        rotations = np.empty((n, 3, 3, size))  # [j, k, i]: element (i, k) of joint j's rotation
        origins = np.empty((n, 3, size))
        axes_world = np.empty((n, 3, size))
        for j in range(n):
            origin = origin + self._along(columns, translations[j])
            if not self._identity_placement[j]:
                columns = _turned_columns(columns, self.placement_rotation[j])
            if turns is not None and turns[j] is not None:
                turn = np.broadcast_to(turns[j], batch + (3, 3)).reshape(size, 3, 3)
                columns = _turned_columns(columns, np.moveaxis(turn, 0, -1))
            origins[j] = origin
            aligned = self._aligned_axes[j]
            if self.prismatic[j]:
                axes_world[j] = self._along(columns, self.axes[j])
                origin = origin + (MM_PER_M * q_last[j]) * axes_world[j]
                rotations[j] = columns
            else:
                columns = _hinge_turn(columns, self.axes[j], aligned, s[j], c[j], rotations[j])
                if aligned is None:
                    axes_world[j] = self._along(columns, self.axes[j])
                else:  # the turned frame keeps its axis column
                    np.multiply(columns[aligned[0]], aligned[1], out=axes_world[j])
        tool_origin = origin + self._along(columns, translations[n])
        tool_rotation = _turned_columns(columns, self.placement_rotation[n])
        rotations = _batch_first(rotations.transpose(0, 2, 1, 3), batch)
        origins_last, axes_last = origins.transpose(1, 0, 2), axes_world.transpose(1, 0, 2)
        origins, axes_world = _batch_first(origins, batch), _batch_first(axes_world, batch)
        tool_rotation = _batch_first(tool_rotation.transpose(1, 0, 2), batch)
        tool_origin = _batch_first(tool_origin, batch)
        angles = None if turns is None else deviation.placement_rotations_rad()
        return ChainPose(self, rotations, origins, axes_world, tool_rotation, tool_origin,
                         target_shifts, angles, q, (origins_last, axes_last))

    @staticmethod
    def _along(columns: np.ndarray, vector: np.ndarray) -> np.ndarray:
        """R v for R's batch-last columns (3, 3, N) and v (3,) or batch-last (3, N): (3, N)."""
        if vector.ndim == 1:  # a placement's offset or axis: mostly along one coordinate
            terms = [columns[k] * vector[k] for k in range(3) if vector[k] != 0.0]
            return sum(terms[1:], terms[0]) if terms else np.zeros(columns.shape[1:])
        return sum(vector[k] * columns[k] for k in range(3))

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


def _batch_first(values: np.ndarray, batch: tuple) -> np.ndarray:
    """A batch-last array (..., N) as a contiguous (*batch, ...) one."""
    return np.ascontiguousarray(np.moveaxis(values, -1, 0)).reshape(batch + values.shape[:-1])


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
        frames_components_first: ``(origins, axes)`` again, each of shape (3, n, N) for the
            flattened batch N, as the forward kinematics computed them (products along the
            batch run several times faster in this layout), or None.

    What is derived from the pose (a point, a point's joint Jacobian) is kept with it by
    :meth:`derived`: B, dB/dq, the compliance columns and the planners' penalty all need the same
    Jacobian of the same poses.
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
    frames_components_first: tuple[np.ndarray, np.ndarray] | None = None
    _derived: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def derived(self, key: tuple, compute):
        """``compute()`` for this pose, evaluated once per ``key``; its arrays come back read-only,
        so that no caller can change what the next one reads."""
        if key not in self._derived:
            value = compute()
            for array in value if isinstance(value, tuple) else (value,):
                array.flags.writeable = False
            self._derived[key] = value
        return self._derived[key]

    def point(self, name: str = "smr") -> np.ndarray:
        """Base-frame position of a named tool point, shape (..., 3), in [mm]."""
        return self.derived(("point", name), lambda: self._point(name))

    def _point(self, name: str) -> np.ndarray:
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
        return np.einsum("...ij,...j->...i", frame, np.cos(alpha) * v + np.sin(alpha) * cross(u, v))


def _frame_placement(model, name: str, last_joint: int):
    if not model.existFrame(name):
        raise ModelFileError(f"the pinocchio model has no frame '{name}'")
    frame = model.frames[model.getFrameId(name)]
    if frame.parentJoint != last_joint:
        raise ModelFileError(f"frame '{name}' must be carried by the last joint")
    return frame.placement
