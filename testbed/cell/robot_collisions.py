"""The robot's own collision model, in every scenario: its links with each other, and with the floor.

A pose keeps it when every pair of the robot's colliding geoms that is checked lies at least
``clearance_mm`` apart, and every link at least that far from the floor, the plane z = 0 of the
base frame that the base stands on. The pairs checked are those of links that are not adjacent:

- MuJoCo's parent filter skips a body and its parent (bodies welded together count as one body:
  the tool bolted to the flange is part of the last link), and geoms of one body never collide;
- a link whose parent is welded to the world (the first link on its base) is excluded explicitly
  (:func:`testbed.cell.scene.robot_spec`), since MuJoCo's filter does not reach there;
- the model file's own ``<contact><exclude>`` pairs, which a file states for links the joints
  cannot bring together or apart (the UR5e's three; its README gives the distances), so that no
  clearance between them could ever be kept;
- the floor is a world geom, never checked against the bodies welded to the world (the base).

The scene is the cell's (:mod:`testbed.cell.scene`) without its obstacles, tracker and beam,
compiled with the cell's collision options (:func:`testbed.cell.cell_model.set_check_options`:
exact convex distances). In a scenario with a cell, C5 checks the same pairs and the floor with
the cell's clearance, and the planners ask the cell instead (:mod:`testbed.planning.feasibility`).

Per pose, one :func:`mujoco.mj_kinematics` and one :func:`mujoco.mj_collision`. With every geom's
margin half the clearance, MuJoCo reports exactly the pairs nearer than the clearance, so
:meth:`RobotCollisions.collision_free` reads no contact at all; :meth:`RobotCollisions.check`
widens the margins to report each pose's least distance up to ``REPORT_RANGE_MM`` beyond it.
"""

from __future__ import annotations

import copy
import functools
from dataclasses import dataclass

import mujoco
import numpy as np

from testbed.cell.cell_model import MM_PER_M, REPORT_RANGE_MM, set_check_options
from testbed.cell.scene import robot_spec
from testbed.errors import InputError
from testbed.robot.robot_model import RobotModel
from testbed.scenario.cell_spec import CellSpec

DEFAULT_CLEARANCE_MM = CellSpec.clearance_mm  # docs/cell.md's, for scenarios without a cell


@dataclass(frozen=True, eq=False)  # holds arrays
class CollisionCheck:
    """The robot's collision model at N poses.

    Attributes:
        margin_mm: The least distance between two checked links, or a link and the floor, minus
            ``clearance_mm``, shape (N,), in [mm]; ``REPORT_RANGE_MM`` where nothing is that near.
        pair: The two geoms of that distance, shape (N, 2); -1 where none is in range.
        labels: What messages call each geom, by geom id.
        clearance_mm: The clearance, in [mm].
    """

    margin_mm: np.ndarray
    pair: np.ndarray
    labels: tuple[str, ...]
    clearance_mm: float

    def __len__(self) -> int:
        return len(self.margin_mm)

    @property
    def collision_free(self) -> np.ndarray:
        """Shape (N,): whether each pose keeps the clearance."""
        return self.margin_mm >= 0

    def failure(self, i: int) -> str:
        """What pose ``i`` (from 0) violates, "" where it keeps the clearance."""
        if self.collision_free[i]:
            return ""
        a, b = (self.labels[g] for g in self.pair[i])
        gap = self.margin_mm[i] + self.clearance_mm
        apart = f"are {gap:.1f} mm apart" if gap >= 0 else f"overlap by {-gap:.1f} mm"
        return (f"pose {i + 1}: collision: {a} and {b} {apart}, inside the {self.clearance_mm:g} mm "
                f"clearance (margin {self.margin_mm[i]:+.1f} mm)")


@dataclass(frozen=True, eq=False)  # holds a MuJoCo model; one object per robot file and clearance
class RobotCollisions:
    """A robot's collision geometry and, optionally, the floor, compiled for the checks.

    Attributes:
        robot: The robot.
        clearance_mm: The least distance kept between checked links, and from the floor, in [mm].
        floor: Whether the floor is checked.
        model: The compiled scene, every geom's margin half the clearance.
        labels: What messages call each geom, by geom id ("" for one that collides with nothing).
    """

    robot: RobotModel
    clearance_mm: float
    floor: bool
    model: mujoco.MjModel
    labels: tuple[str, ...]

    @classmethod
    def build(cls, robot: RobotModel, clearance_mm: float = DEFAULT_CLEARANCE_MM,
              floor: bool = True) -> RobotCollisions:
        """Compile the robot's collision scene.

        Raises:
            InputError: a negative clearance.
        """
        if not clearance_mm >= 0:
            raise InputError(f"clearance_mm = {clearance_mm!r}: give the least distance between "
                             f"links, and from the floor, in [mm] (>= 0)")
        spec, names = robot_spec(robot, floor)
        model = spec.compile()
        set_check_options(model, clearance_mm / MM_PER_M)
        return cls(robot, float(clearance_mm), floor, model,
                   tuple(names.get(model.geom(g).name, "") for g in range(model.ngeom)))

    @classmethod
    def cached(cls, robot: RobotModel, clearance_mm: float = DEFAULT_CLEARANCE_MM,
               floor: bool = True) -> RobotCollisions:
        """The collision scene of ``robot``, compiled once per robot file in each process (a worker
        receives its own unpickled copy of the robot with every task)."""
        return _cached(robot.mjcf_path, float(clearance_mm), bool(floor))

    def collision_free(self, q_rad) -> np.ndarray:
        """Shape (N,): whether each configuration (N, n) [rad] ([m]) keeps the clearance."""
        q = self._poses(q_rad)
        data = mujoco.MjData(self.model)
        qpos = data.qpos[: q.shape[1]]  # the robot's joints are the scene's only ones, in order
        free = np.empty(len(q), dtype=bool)
        for i, qi in enumerate(q):
            qpos[:] = qi
            mujoco.mj_kinematics(self.model, data)
            mujoco.mj_collision(self.model, data)
            free[i] = data.ncon == 0
        return free

    def check(self, q_rad) -> CollisionCheck:
        """Each configuration's least distance and its pair, up to ``REPORT_RANGE_MM`` beyond the
        clearance."""
        q = self._poses(q_rad)
        model = copy.copy(self.model)
        set_check_options(model, (self.clearance_mm + REPORT_RANGE_MM) / MM_PER_M)
        data = mujoco.MjData(model)
        qpos = data.qpos[: q.shape[1]]
        margin = np.full(len(q), REPORT_RANGE_MM)
        pair = np.full((len(q), 2), -1)
        for i, qi in enumerate(q):
            qpos[:] = qi
            mujoco.mj_kinematics(model, data)
            mujoco.mj_collision(model, data)
            if data.ncon:
                nearest = int(np.argmin(data.contact.dist))
                value = data.contact.dist[nearest] * MM_PER_M - self.clearance_mm
                if value < REPORT_RANGE_MM:
                    margin[i], pair[i] = value, data.contact.geom[nearest]
        return CollisionCheck(margin, pair, self.labels, self.clearance_mm)

    def _poses(self, q_rad) -> np.ndarray:
        q = np.asarray(q_rad, dtype=float)
        n = self.robot.n_joints
        if q.ndim != 2 or q.shape[1] != n or not np.all(np.isfinite(q)):
            raise InputError(f"the poses to check must be finite joint values of shape (N, {n}), "
                             f"got shape {q.shape}")
        return q


@functools.lru_cache(maxsize=16)
def _cached(path, clearance_mm: float, floor: bool) -> RobotCollisions:
    from testbed.robot.robot_model import load_robot

    return RobotCollisions.build(load_robot(path), clearance_mm, floor)
