"""A measuring tour as a neutral CSV: one row per point in visiting order, for any controller.

Columns: ``step`` (from 1), ``kind`` (``home``, ``pose``, ``via``), ``plan_row`` (the plan's row
measured, from 1; 0 for home and via points), the robot's joint columns ``q1_deg … qn_deg`` in
the controller's angles (as the plan's: ``testbed.robot.controller_angles``), the load columns
``fx_N … mz_Nm`` (the pose's wrench, base frame; zeros at home and via points), ``change_load``
(1 where the operator hangs, changes or takes off a load before the reading), ``move_s`` (the PTP
time of the move that reaches the point [s]), ``settle_s`` and ``measure_s`` (the waits there, 0
except at poses [s]). The joint angles are written with the decimals the controller's resolution
has (``controller_resolution_deg``: 0.001° gives ``-20.263``, not the ``-20.263000000000002`` of
a round trip through radians), which is what a controller is given: the rows of kind ``pose``,
read as a plan, give back the poses of a plan whose angles are on the controller's steps (every
planner's and every plan file's); the other numbers in full precision.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from testbed.atomic import write_csv
from testbed.pose_set import LOAD_COLUMNS
from testbed.program.measuring_tour import MeasuringTour
from testbed.robot.robot_model import RobotModel


def program_table(tour: MeasuringTour, robot: RobotModel) -> pd.DataFrame:
    """The tour's rows as a table."""
    steps = tour.steps
    pose = np.array([s.kind == "pose" for s in steps])
    q = robot.to_table_units(robot.to_controller(np.array([s.q_rad for s in steps])))
    q = np.column_stack([np.round(column, _decimals(step)) for column, step in
                         zip(q.T, np.broadcast_to(robot.controller_resolution_deg, q.shape[1:]),
                             strict=True)])
    data = {"step": np.arange(1, len(steps) + 1), "kind": [s.kind for s in steps],
            "plan_row": [s.plan_row for s in steps]}
    data |= dict(zip(robot.joint_columns, q.T, strict=True))
    data |= dict(zip(LOAD_COLUMNS, np.array([s.load for s in steps]).T, strict=True))
    data |= {"change_load": [int(s.change_load) for s in steps],
             "move_s": [s.move_s for s in steps],
             "settle_s": np.where(pose, tour.settings.settle_s, 0.0),
             "measure_s": np.where(pose, tour.settings.measure_s, 0.0)}
    return pd.DataFrame(data)


def write_program_csv(tour: MeasuringTour, robot: RobotModel, path: Path) -> Path:
    """Write the table atomically; returns the path."""
    write_csv(path, program_table(tour, robot))  # floats as Python's shortest exact repr
    return path


def _decimals(step: float) -> int:
    """The decimals that write every multiple of ``step`` exactly (0.001 -> 3, 0.0005 -> 4), or
    17 significant digits' worth for a step with no short decimal form."""
    for decimals in range(12):
        if abs(round(step, decimals) - step) <= 1e-12 * step:
            return decimals
    return 15
