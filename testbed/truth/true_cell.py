"""The work cell as a drawn truth makes it: the true robot, tracker and SMR, sagged, checked for C5-C7.

The planner keeps C5-C7 in the nominal cell with margins from the scenario's stated spreads
(:mod:`testbed.cell.margins`); whether a plan holds in the real cell is checked here, on the truth
side, without that linearisation:

- the robot is the truth's (its deviated geometry and SMR, :func:`perturb_spec`, as
  :class:`~testbed.truth.simulated_robot.SimulatedRobot` places it), among the scenario's
  obstacles (:mod:`testbed.cell.scene`), with the tracker head, its tripod and the beam's pivot
  where the truth's registration put them;
- each pose stands where the truth's statics hold it under its load, the arm's weight, the
  calibration tool and the compensator (:meth:`SimulatedRobot.equilibrium`): the joint values
  MuJoCo's equilibrium gives, in the same coordinates as the scene's;
- MuJoCo then checks C5-C7 there (:class:`~testbed.cell.cell_checker.CellChecker`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable

import numpy as np

from testbed.cell import CellCheck, CellChecker, CellModel
from testbed.pose_set import PoseSet
from testbed.robot.perturbation import perturb_spec
from testbed.robot.robot_model import RobotModel
from testbed.scenario.cell_spec import CellSpec
from testbed.scenario.scenario_on_robot import ScenarioOnRobot
from testbed.scenario.tracker import TrackerSpec, xyz_angles
from testbed.seeds import streams
from testbed.truth.simulated_robot import SimulatedRobot
from testbed.truth.true_robot import TrueRobot


def true_cell(truth: TrueRobot, robot: RobotModel, cell: CellSpec, tracker: TrackerSpec) -> CellModel:
    """The cell with the truth's robot in it and its tracker where the truth stood it."""
    arm = perturb_spec(robot.spec(), truth.deviation, robot)
    if truth.tracker is not None:
        tracker = dataclasses.replace(tracker, position_mm=tuple(truth.tracker.position_mm.tolist()),
                                      rotation_rad=tuple(xyz_angles(truth.tracker.rotation).tolist()))
    return CellModel.build(robot, cell, tracker, arm)


def true_cell_check(simulated: SimulatedRobot, cell: CellSpec, tracker: TrackerSpec,
                    experiments: PoseSet) -> CellCheck:
    """C5-C7 of each experiment in the truth's cell, where the truth's statics hold it.

    Args:
        simulated: The true robot as the scenario simulates it (with its weight and the cell's
            loads: :meth:`SimulatedRobot.with_cell_loads`).
        cell: The scenario's cell.
        tracker: The scenario's tracker (its nominal placement: the truth's replaces it).
        experiments: The commanded poses and their loads.
    """
    standing = simulated.equilibrium(experiments).qpos_rad
    with CellChecker(true_cell(simulated.truth, simulated.robot, cell, tracker)) as checker:
        return checker.check(standing)


def drawn_cell_checks(experiments: PoseSet, scenario: ScenarioOnRobot,
                      seeds: Iterable[int]) -> list[CellCheck]:
    """C5-C7 of the experiments in one drawn truth per seed: the truth the campaign with that
    ``--seed`` draws (its truth stream, :class:`TrueRobot.draw` of the scenario's ``[truth]``),
    simulated with the cell's loads, its tracker where that truth stood it."""
    robot = scenario.robot
    out = []
    for seed in seeds:
        truth = TrueRobot.draw(np.random.default_rng(streams(int(seed)).truth), scenario.truth,
                               robot, scenario.tracker)
        out.append(true_cell_check(SimulatedRobot.with_cell_loads(truth, robot), scenario.cell,
                                   scenario.tracker, experiments))
    return out
