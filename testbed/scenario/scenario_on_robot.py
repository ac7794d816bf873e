"""A scenario resolved on one robot: every value a stage needs, fixed once and handed to all of them.

A :class:`~testbed.scenario.scenario.Scenario` states its numbers for the KR 270 and an intent
("geometric", "elastostatic") that another robot reads in its own terms (docs/scenarios.md, "Any
robot"). :class:`ScenarioOnRobot` is that reading done: the identified set, the test pose and force,
the loads and the work cell as they are on the robot, validated against it. It is built by
:func:`testbed.resolution.resolve` (which needs the estimator's minimal set) and is immutable, as
pinocchio's ``Model`` is: the planning problem, the planners, the measurement, the identification,
the validation and the campaign all take the same object, and none resolves the scenario again.

This module holds data only, so the truth side may read the pieces it needs without the estimator.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from testbed.robot.parameters import ParameterSet
from testbed.robot.wrench import Wrench
from testbed.scenario.cell_spec import CellSpec
from testbed.scenario.constraints import Constraints
from testbed.scenario.model_spec import ModelSpec
from testbed.scenario.scenario import Scenario
from testbed.scenario.tracker import TrackerNoise, TrackerSpec
from testbed.scenario.truth_spec import TruthSpec

if TYPE_CHECKING:  # the robot model imports MuJoCo; a scenario is read without it
    from testbed.robot.robot_model import RobotModel


@dataclass(frozen=True)
class Reduction:
    """How a parameter selection was reduced to its minimal identifiable set.

    Attributes:
        selection: The robot's selection that was reduced (its names joined by ``+``).
        merges: One line per parameter that merged into others (``"base.z_mm merges into d1"``).
        combinations: What each kept parameter that absorbed others stands for, by name
            (``{"d1": "d1 + base.z_mm"}``).
        merged: ``(dropped, kept ones)`` per merged parameter (``("base.z_mm", "d1")``).
        unseen: The parameters no measurement moves.
    """

    selection: str
    merges: tuple[str, ...] = ()
    combinations: dict[str, str] = field(default_factory=dict)
    merged: tuple[tuple[str, str], ...] = ()
    unseen: tuple[str, ...] = ()

    @property
    def described(self) -> tuple[str, ...]:
        """The merges, then what the kept parameters stand for (``"d1' = d1 + base.z_mm"``)."""
        return self.merges + tuple(f"{name}' = {combination}"
                                   for name, combination in self.combinations.items())


@dataclass(frozen=True, eq=False)  # holds arrays and the robot: compare fields, not objects
class ScenarioOnRobot:
    """A scenario on one robot, resolved and validated (:func:`testbed.resolution.resolve`).

    Attributes:
        scenario: The scenario as given (its KR 270 numbers and intent).
        robot: The robot it is resolved on.
        parameters: The identified set, in the robot's space.
        reduction: How ``parameters`` was reduced to the minimal set; None for a set identified
            as given.
        test_pose_rad: The test pose q0, shape (n,), in [rad] ([m] for a slide).
        test_force_N: The force at the test pose, base frame, shape (3,), in [N].
        max_force_N: Largest vertical pulling force of an experiment, in [N]; 0 for no loads.
        constraints: The work cell's constraints on the robot (lengths scaled by reach, C2 by
            rating).
        truth: How the simulated robot is drawn, its deviating set in the robot's space.
        tracker: The tracker, placed on the robot (its folder's cell, or the named placement
            scaled by reach: :mod:`testbed.scenario.robot_cell`).
        cell: The work cell on the robot, likewise; None for none.
    """

    scenario: Scenario
    robot: RobotModel = field(repr=False)
    parameters: ParameterSet
    reduction: Reduction | None
    test_pose_rad: np.ndarray
    test_force_N: np.ndarray
    max_force_N: float
    constraints: Constraints
    truth: TruthSpec
    tracker: TrackerSpec
    cell: CellSpec | None

    def __post_init__(self) -> None:
        for name in ("test_pose_rad", "test_force_N"):
            values = np.array(getattr(self, name), dtype=float)
            values.flags.writeable = False
            object.__setattr__(self, name, values)

    # --- what the scenario states and the robot does not change --------------------------------

    @property
    def name(self) -> str:
        return self.scenario.name

    @property
    def loaded(self) -> bool:
        """Whether experiments may carry a load."""
        return self.scenario.loaded

    @property
    def loads_required(self) -> bool:
        """Whether every experiment is loaded (C3 then binds on all of them)."""
        return self.scenario.loads_required

    @property
    def minimal_set(self) -> bool:
        return self.scenario.minimal_set

    @property
    def sigma_mm(self) -> float:
        """The tracker's isotropic noise per coordinate, in [mm] (``Scenario.sigma_mm``)."""
        return self.scenario.sigma_mm

    @property
    def noise(self) -> TrackerNoise:
        """The tracker's error model (``Scenario.noise``)."""
        return self.scenario.noise

    @property
    def model(self) -> ModelSpec:
        return self.scenario.model

    # --- derived -------------------------------------------------------------------------------

    @property
    def test_wrench(self) -> Wrench:
        """The wrench at the test pose: ``test_force_N`` and no moment."""
        return Wrench(self.test_force_N, np.zeros(3))

    @property
    def merges(self) -> tuple[str, ...]:
        """What merged in the reduction and what the kept parameters stand for; empty for a set
        identified as given."""
        return () if self.reduction is None else self.reduction.described

    def as_scenario(self) -> Scenario:
        """The scenario with every value as it is on the robot, which resolves on it to this.

        What a results folder records (``config.toml``): the identified set in the robot's names
        (the reduced selection, with ``minimal_set``, when a reduction found it), the test pose in
        [deg] ([mm] for a slide), the forces, the constraints, the tracker's placement and the
        work cell on the robot, the truth's deviating set.
        """
        if self.reduction is None:  # the robot reads the selection as given
            parameters, minimal = self.scenario.parameters, self.scenario.minimal_set
        else:
            parameters, minimal = self.reduction.selection, True
        given = self.scenario.test_pose_deg
        if len(given) != self.robot.n_joints or not np.array_equal(
                self.robot.from_table_units(given), self.test_pose_rad):  # the robot's keyframe
            given = tuple(self.robot.to_table_units(self.test_pose_rad).tolist())
        return dataclasses.replace(
            self.scenario, parameters=parameters, minimal_set=minimal,
            max_force_N=float(self.max_force_N), test_pose_deg=tuple(given),
            test_force_N=tuple(float(f) for f in self.test_force_N),
            constraints=self.constraints, truth=self.truth, tracker=self.tracker, cell=self.cell)

