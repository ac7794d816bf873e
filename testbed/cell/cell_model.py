"""The compiled work cell: the MuJoCo model of :mod:`testbed.cell.scene` and what each of its geoms is.

Compiled once per robot and scenario, with the collision options the checks rely on whatever the
robot's file sets: contacts and the parent filter on, MuJoCo's native convex solver, each geom's
own margin; and two of MuJoCo's defaults off:

- the midphase, whose per-body bounding-volume trees drop pairs nearer than their margin that do
  not touch (it misses a wrist pair 19 mm apart, measured by ``mj_geomDistance``; the beam's
  tree would also keep its compiled length). It tests a tree's inner boxes with the bodies'
  ``body_margin``, which the compiler derives from the geoms' margins and which keeps its
  compiled 0 when the margins are set afterwards, as here; given the geoms' margin it drops no
  pair (the robot's check on 5,000 random KR 270 and UR5e poses: every margin and pair equal),
  but it is slower for these few-geom bodies (0.75x and 0.49x the rate without it, measured), so
  it stays off;
- the multiple contacts of convex pairs, whose distances are not the pair's (2.1 mm more than the
  exact 4.8 mm between a wrist box and the fence; one contact per pair gives it to 1 µm).

Every geom's margin is half of ``clearance_mm`` + :data:`REPORT_RANGE_MM`, so that MuJoCo (which
sums a pair's margins) reports every pair up to that distance: the checks' margins are exact up
to :data:`REPORT_RANGE_MM` and reported as that beyond it.

The robot's base (the bodies welded to the world) never moves, so it is checked against the cell
once, here: an obstacle inside the clearance of the base is refused (the floor it stands on
excepted).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import mujoco
import numpy as np

from testbed.cell.scene import BEAM_GEOM, CELL_BIT, FLOOR_GEOM, ROBOT_BIT, TRACKER_HEAD_SITE, build_spec
from testbed.errors import InputError, ModelFileError
from testbed.robot.model_file import SMR_SITE
from testbed.robot.robot_model import RobotModel
from testbed.scenario.cell_spec import CellSpec
from testbed.scenario.tracker import TrackerSpec

MM_PER_M = 1000.0
REPORT_RANGE_MM = 50.0  # margins are exact up to this, and reported as this beyond it
_OFF = (mujoco.mjtDisableBit.mjDSBL_CONTACT | mujoco.mjtDisableBit.mjDSBL_FILTERPARENT
        | mujoco.mjtDisableBit.mjDSBL_NATIVECCD)
_ALSO_OFF = mujoco.mjtDisableBit.mjDSBL_MIDPHASE | mujoco.mjtDisableBit.mjDSBL_MULTICCD


@dataclass(frozen=True, eq=False)  # holds a MuJoCo model; one object per robot and cell
class CellModel:
    """A robot in its work cell, compiled for the checks.

    Attributes:
        robot: The robot.
        cell: The cell's obstacles and clearances.
        tracker: The tracker: where it stands, the SMR's opening axis and acceptance.
        model: The compiled scene (the checks copy it, one per thread).
        labels: What messages call each geom, by geom id ("" for one that collides with nothing).
        beam_geom: The beam's capsule.
        smr_site: The ``smr`` site, z along the SMR's opening axis.
        head_site: The ``tracker_head`` site, at the beam's pivot.
    """

    robot: RobotModel
    cell: CellSpec
    tracker: TrackerSpec
    model: mujoco.MjModel
    labels: tuple[str, ...]
    beam_geom: int
    smr_site: int
    head_site: int

    @classmethod
    def build(cls, robot: RobotModel, cell: CellSpec, tracker: TrackerSpec,
              arm: mujoco.MjSpec | None = None) -> CellModel:
        """Compile the cell of :func:`testbed.cell.scene.build_spec` and check the robot's base.

        Args:
            arm: The robot's specification to place in the cell (default: the nominal file's;
                the truth side gives its perturbed robot's, with the tracker where it stands).

        Raises:
            InputError: the cell cannot be compiled, or an obstacle is inside the clearance of
                the robot's base.
        """
        spec, names = build_spec(robot, cell, tracker, arm)
        try:
            model = spec.compile()
        except ValueError as exc:
            raise InputError(f"[cell]: MuJoCo cannot build the cell around {robot.mjcf_path.name} "
                             f"({exc}); check the obstacles' names and the [cell] mjcf file") from None
        adr = model.jnt_qposadr[[model.joint(name).id for name in robot.joint_names]]
        if not np.array_equal(adr, np.arange(robot.n_joints)):  # the checks write qpos[:n]
            raise ModelFileError(f"{robot.mjcf_path}: the cell needs the robot's joints first in "
                                 f"qpos, in chain order; found them at {adr.tolist()}")
        # every pair to the report range beyond C5's clearance (C6's beam needs less)
        set_check_options(model, (cell.clearance_mm + REPORT_RANGE_MM) / MM_PER_M)
        scene = cls(robot, cell, tracker, model,
                    tuple(names.get(model.geom(g).name, "") for g in range(model.ngeom)),
                    model.geom(BEAM_GEOM).id, model.site(SMR_SITE).id,
                    model.site(TRACKER_HEAD_SITE).id)
        scene._check_base()
        return scene

    @classmethod
    def of(cls, robot: RobotModel, scenario) -> CellModel:
        """The cell of a scenario (its ``cell`` and ``tracker``), cached per robot and scenario.

        Raises:
            InputError: the scenario has no cell.
        """
        if scenario.cell is None:
            raise InputError(f"the '{scenario.name}' scenario has no work cell; use the 'cell' "
                             f"scenario, or describe the cell in a [cell] table")
        return cls.cached(robot, scenario.cell, scenario.tracker)

    @classmethod
    def cached(cls, robot: RobotModel, cell: CellSpec, tracker: TrackerSpec) -> CellModel:
        """The cell of ``cell`` and ``tracker``, compiled once per robot file in each process."""
        return _cached(robot, cell, tracker)

    @property
    def head_m(self) -> np.ndarray:
        """The beam's pivot in the base frame, shape (3,), in [m]."""
        return self.tracker.head_mm / MM_PER_M

    def robot_geoms(self) -> np.ndarray:
        """The robot's colliding geoms, ids."""
        return np.flatnonzero(self.model.geom_contype == ROBOT_BIT)

    def cell_geoms(self) -> np.ndarray:
        """The cell's colliding geoms (the tracker head and tripod among them), ids."""
        return np.flatnonzero(self.model.geom_contype == CELL_BIT)

    def _check_base(self) -> None:
        """Refuse an obstacle inside the clearance of the robot's fixed base (not the floor)."""
        m = self.model
        data = mujoco.MjData(m)
        mujoco.mj_kinematics(m, data)
        fixed = [g for g in self.robot_geoms() if m.body_weldid[m.geom_bodyid[g]] == 0]
        floor = m.geom(FLOOR_GEOM).id if self.cell.floor else -1
        limit_m = self.cell.clearance_mm / MM_PER_M
        for obstacle in (g for g in self.cell_geoms() if g != floor):
            for geom in fixed:
                distance_m = mujoco.mj_geomDistance(m, data, int(geom), int(obstacle), 1.0, None)
                if distance_m < limit_m:
                    gap_mm = distance_m * MM_PER_M
                    where = f"is {gap_mm:.1f} mm from" if gap_mm >= 0.05 else \
                        f"overlaps by {max(-gap_mm, 0.0):.1f} mm"
                    raise InputError(
                        f"[cell]: {self.labels[obstacle]} {where} the robot's base "
                        f"({self.labels[geom]}), inside clearance_mm = {self.cell.clearance_mm:g}; "
                        f"move it clear of the base")


def set_check_options(model: mujoco.MjModel, detection_m: float) -> None:
    """Give a compiled model the collision options the checks rely on (see the module): contacts,
    the parent filter and MuJoCo's native convex solver on, the midphase and multiple contacts off,
    no override; and every geom half of ``detection_m`` [m] of margin, so that MuJoCo reports each
    pair nearer than ``detection_m``, with its signed distance."""
    model.opt.disableflags &= ~int(_OFF)
    model.opt.disableflags |= int(_ALSO_OFF)
    model.opt.enableflags &= ~int(mujoco.mjtEnableBit.mjENBL_OVERRIDE)
    model.geom_margin[:] = detection_m / 2  # a pair's margin is the sum of its geoms'


def _cached(robot: RobotModel, cell: CellSpec, tracker: TrackerSpec) -> CellModel:
    """Keyed by the robot's file: a worker process receives its own unpickled copy of the robot
    with every task, and a key by object would compile the scene again each time."""
    return _cached_of_file(robot.mjcf_path, cell, tracker)


@functools.lru_cache(maxsize=8)
def _cached_of_file(path, cell: CellSpec, tracker: TrackerSpec) -> CellModel:
    from testbed.robot.robot_model import load_robot

    return CellModel.build(load_robot(path), cell, tracker)
