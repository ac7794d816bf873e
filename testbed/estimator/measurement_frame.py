"""The frame the tracker reports in, and the base frame's placement in it (docs/cell.md).

A tracker in its own frame sees a base-frame point p_B at

    p_T = Rᵀ (Rot(a, b, c) p_B + t − h),    Rot = Rx(a) Ry(b) Rz(c),

with (R, h) the nominal placement of the tracker in the base frame (its axes and its head, from
the scenario) and (t, a, b, c) the six ``frame`` parameters (``base.x_mm`` … ``base.rot_z_rad``):
the robot base frame's placement in its nominal one, which the estimator identifies with the
robot's parameters. Rz turns first, so ``base.rot_z_rad`` and a zero offset of a first joint about
the base's z axis are one motion, not merely alike to first order, and a plan's minimal set can
keep either. In the base frame (the paper's assumption), R = I and h = 0.

Only the nominal (R, h) is known to the estimator; the truth's placement stays on the truth's
side (:mod:`testbed.truth.laser_tracker`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from testbed.errors import InputError
from testbed.estimator.vectors import cross
from testbed.robot.parameters import ParameterSet
from testbed.scenario.tracker import TrackerSpec, xyz_rotation


@dataclass(frozen=True, eq=False)
class MeasurementFrame:
    """The nominal frame measurements are in, in the robot base frame.

    Attributes:
        name: ``"base"`` or ``"tracker"``.
        rotation: R, the frame's axes in the base frame, shape (3, 3).
        origin_mm: h, its origin (the tracker head) in the base frame, shape (3,), in [mm].
    """

    name: str
    rotation: np.ndarray
    origin_mm: np.ndarray

    @classmethod
    def base(cls) -> MeasurementFrame:
        return cls("base", np.eye(3), np.zeros(3))

    @classmethod
    def of(cls, tracker: TrackerSpec) -> MeasurementFrame:
        """The frame a scenario's tracker reports in (its nominal placement)."""
        if not tracker.in_tracker_frame:
            return cls.base()
        return cls("tracker", tracker.rotation, tracker.head_mm)

    @property
    def is_base(self) -> bool:
        return self.name == "base"

    def from_base(self, points_mm: np.ndarray) -> np.ndarray:
        """Base-frame points (..., 3) in this frame at the nominal registration, [mm]."""
        return (np.asarray(points_mm, dtype=float) - self.origin_mm) @ self.rotation

    def to_base(self, points_mm: np.ndarray) -> np.ndarray:
        """Points of this frame (..., 3) in the base frame at the nominal registration, [mm]."""
        return np.asarray(points_mm, dtype=float) @ self.rotation.T + self.origin_mm

    def beam_mm(self, points_mm: np.ndarray) -> np.ndarray:
        """The beam from the nominal tracker head h to points given in this frame, in this frame's
        axes: the points themselves in the tracker frame, p − h in the base frame."""
        points = np.asarray(points_mm, dtype=float)
        return points if not self.is_base else points - self.origin_mm


def check_measurement_frame(found: str, frame: MeasurementFrame, source: str) -> None:
    """Refuse measurements in another frame than the one the model predicts in.

    Args:
        found: The measurements' frame (their ``frame`` column; ``"base"`` without one).
        frame: The model's measurement frame (a scenario's ``[tracker] frame``).
        source: The measurements' name in messages.

    Raises:
        InputError: naming both frames and what to change.
    """
    if found == frame.name:
        return
    if found == "tracker":
        raise InputError(
            f"{source}: the positions are in the tracker's frame (column frame = 'tracker'), but "
            f"the scenario reads them in the robot's base frame ([tracker] frame = 'base'): use "
            f"a scenario whose tracker reports in its own frame (cell, or [tracker] frame = "
            f"'tracker' in a --config), or convert the positions to the base frame and drop the "
            f"frame column"
        )
    raise InputError(
        f"{source}: the positions are in the robot's base frame (the table has no frame column, "
        f"or frame = 'base'), but the scenario reads them in the tracker's frame ([tracker] frame "
        f"= 'tracker'): if they are the tracker's own readings, add a column frame = 'tracker'; "
        f"if they are in the base frame, use a scenario with [tracker] frame = 'base'"
    )


def apply_frame(frame: MeasurementFrame, params: ParameterSet, values: np.ndarray,
                positions_mm: np.ndarray, jacobian: np.ndarray | None = None):
    """Base-frame positions (N, 3) and their Jacobian (N, 3, p) in ``frame``, exactly.

    ``jacobian``'s robot columns are the base frame's dp_B/dX; its frame columns are replaced by
    the exact derivatives of the placement: d/dt = Rᵀ e_i, d/da = Rᵀ (e_x × Rot p),
    d/db = Rᵀ Rx (e_y × Ry Rz p), d/dc = Rᵀ Rx Ry (e_z × Rz p). The robot columns turn with
    Rᵀ Rot. Without frame parameters and in the base frame nothing changes.
    """
    frame_mask = params.mask("frame")
    if frame.is_base and not frame_mask.any():
        return positions_mm, jacobian
    placement = np.zeros(values.shape[:-1] + (6,))
    for col in np.flatnonzero(frame_mask):
        placement[..., params.specs[col].axis] = values[..., col]
    angles = placement[..., 3:]
    turns = [xyz_rotation(_only(angles, axis)) for axis in range(3)]  # Rx, Ry, Rz
    rot = turns[0] @ turns[1] @ turns[2]
    moved = np.einsum("nij,nj->ni", rot, positions_mm) + placement[..., :3]
    out = (moved - frame.origin_mm) @ frame.rotation
    if jacobian is None:
        return out, None
    jac = np.einsum("nij,njp->nip", rot, jacobian)
    eye = np.eye(3)
    z_turned = np.einsum("nij,nj->ni", turns[2], positions_mm)
    yz_turned = np.einsum("nij,nj->ni", turns[1], z_turned)
    columns = {0: eye[0], 1: eye[1], 2: eye[2],
               3: cross(eye[0], np.einsum("nij,nj->ni", rot, positions_mm)),
               4: np.einsum("nij,nj->ni", turns[0], cross(eye[1], yz_turned)),
               5: np.einsum("nij,nj->ni", turns[0] @ turns[1], cross(eye[2], z_turned))}
    for col in np.flatnonzero(frame_mask):
        jac[..., col] = columns[params.specs[col].axis]
    return out, np.einsum("ji,njp->nip", frame.rotation, jac)


def _only(angles: np.ndarray, axis: int) -> np.ndarray:
    """Angles (..., 3) with all but one axis zeroed, for one elementary rotation."""
    out = np.zeros_like(angles)
    out[..., axis] = angles[..., axis]
    return out
