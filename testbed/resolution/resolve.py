"""Resolve a scenario on a robot once, by the rule of docs/scenarios.md, "Any robot", and check it.

A value left as the named scenario has it is the robot's (scaled to its reach or rating, its
``test`` keyframe, its identifiable set, the cell its folder states:
:mod:`testbed.scenario.robot_cell`); a value set is used as given. Every check that needs the
robot runs here, so a :class:`~testbed.scenario.scenario_on_robot.ScenarioOnRobot` is valid by
construction.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from testbed.estimator.arm_weight import ArmWeight
from testbed.estimator.minimal_set import MinimalSet, candidates, identifiable_set, minimal_of
from testbed.robot.parameters import ParameterSet
from testbed.robot.robot_model import RobotModel
from testbed.scenario import scaling
from testbed.scenario.consistency import (
    check_compliances_loaded,
    check_loads_allowed,
    check_masses_weighed,
    check_rating,
    check_test_conditions,
)
from testbed.scenario.defaults import SCENARIOS, get_scenario
from testbed.scenario.robot_cell import cell_on_robot, tracker_on_robot
from testbed.scenario.scenario import Scenario
from testbed.scenario.scenario_on_robot import Reduction, ScenarioOnRobot
from testbed.scenario.selection import intent_of, read_selection
from testbed.scenario.truth_spec import TruthSpec
from testbed.setting_values import refuse


def resolve(scenario: Scenario | str, robot: RobotModel) -> ScenarioOnRobot:
    """``scenario`` (or a named one) on ``robot``, every value resolved and checked.

    Raises:
        InputError: naming the key, its value and what to change: parameters neither the robot
            nor the KR 270 knows, forces above the robot's rating or C2, a test pose outside the
            joint limits or of the wrong length, a cell forbidding the loads the scenario needs,
            merged parameters without ``minimal_set``, a truth the robot cannot take.
        IdentifiabilityError: the minimal set has no clear rank gap on the robot.
    """
    scenario = get_scenario(scenario) if isinstance(scenario, str) else scenario
    named = SCENARIOS.get(scenario.name, scenario)
    constraints = scaling.constraints_for(scenario.constraints, named.constraints, robot,
                                          scenario.loaded)
    test_force = np.asarray(scaling.scaled(
        tuple(scenario.test_force_N), tuple(named.test_force_N),
        lambda: scaling.force_ratio(robot, "[scenario] test_force_N")), dtype=float)
    max_force = float(scaling.scaled(scenario.max_force_N, named.max_force_N,
                                     lambda: scaling.force_ratio(robot, "[scenario] max_force_N")))
    check_rating(robot, max_force, constraints.max_force_N, test_force)
    weight = ArmWeight.of(scenario.model, robot)  # with gravity, the weight shows compliances too
    parameters, reduction = _parameters(scenario, robot, max_force, weight)
    check_compliances_loaded(max_force, parameters, scenario.parameters, weight is not None)
    check_loads_allowed(scenario, constraints, parameters)
    test_pose = _test_pose(scenario, named, robot)
    check_test_conditions(test_pose[None], test_force[None], constraints, robot)
    if not scenario.minimal_set:
        _check_no_merged_pair(scenario.parameters, parameters, max_force, robot, weight)
    return ScenarioOnRobot(scenario, robot, parameters, reduction, test_pose, test_force,
                           max_force, constraints, _truth(scenario, scenario.truth, robot),
                           tracker_on_robot(scenario.tracker, named.tracker, robot),
                           cell_on_robot(scenario.cell, named.cell, robot))


def _check_no_merged_pair(selection: str, params: ParameterSet, max_force_N: float,
                         robot: RobotModel, weight: ArmWeight | None = None) -> None:
    """Refuse a parameter set in which position measurements cannot tell some parameters apart.

    Raises:
        InputError: naming ``[scenario] parameters``, each merged pair and what to do.
    """
    merges = minimal_of(robot, params, max_force_N, weight).merges
    if merges:
        refuse("[scenario] parameters", selection, f"keeps parameters that position "
               f"measurements cannot tell apart ({'; '.join(merges)})", "leave out the later "
               "parameter of each pair, or set [scenario] minimal_set = true to identify the "
               "minimal set")


def _parameters(scenario: Scenario, robot: RobotModel, max_force_N: float,
                weight: ArmWeight | None) -> tuple[ParameterSet, Reduction | None]:
    """The identified set on ``robot`` and how it was reduced (None: identified as given).

    ``parameters`` as the robot's space reads it, if it does (the KR 270's ``paper9``, or names
    and sets of the robot's own). Otherwise the scenario's intent, read from the KR 270's set of
    that name (geometric parameters, compliances, or both), made identifiable on the robot with
    position-only measurement and the base and SMR known: the minimal set of its joint placements
    and zero offsets, the compliances that vertical loads up to ``max_force_N`` show, or both
    found together (:func:`testbed.estimator.minimal_set.identifiable_set`). With the arm's
    ``weight`` in the model (``[model] gravity``), the compliances its sag shows count as seen
    too, loaded or not: unloaded measurements identify them.
    """
    own, intent = read_selection("[scenario] parameters", scenario.parameters, robot)
    check_masses_weighed(intent if own is None else own, scenario.parameters, weight is not None)
    if own is not None and not scenario.minimal_set:
        return own, None
    if own is not None:
        selection = scenario.parameters
    else:
        wanted = intent_of(intent)
        identifiable_set(robot, *wanted[:2], max_force_N, wanted[2], weight)  # refuses an empty
        selection = candidates(*wanted)                                        # intent
        own = robot.parameter_set(selection)
    reduced = minimal_of(robot, own, max_force_N, weight)
    return reduced.identifiable, _reduction(selection, reduced)


def _reduction(selection: str, reduced: MinimalSet) -> Reduction:
    fact = reduced.factorisation
    merged = tuple(
        (fact.names[d], " and ".join(fact.names[fact.base[i]]
                                     for i in np.flatnonzero(fact.beta[:, column])))
        for column, d in enumerate(fact.dropped) if d not in fact.unseen)
    return Reduction(selection, reduced.merges, reduced.combinations, merged,
                     tuple(fact.names[i] for i in fact.unseen))


def _test_pose(scenario: Scenario, named: Scenario, robot: RobotModel) -> np.ndarray:
    """The test pose on ``robot``, shape (n,), in [rad] ([m] for a slide).

    ``test_pose_deg`` if it is set (not the named scenario's), else the robot file's ``test``
    keyframe, else the named scenario's pose (the KR 270's q0, whose file has no ``test``). The
    keyframe as a results folder records it (``to_table_units``) is the keyframe, bit for bit: a
    value in [rad] need not survive the trip through [deg].

    Raises:
        InputError: the pose has not one value per joint of the robot.
    """
    keyframe, given = robot.test_q_rad, tuple(scenario.test_pose_deg)
    if keyframe is not None and (given == tuple(named.test_pose_deg) or np.array_equal(
            given, robot.to_table_units(keyframe))):
        return np.array(keyframe, dtype=float)
    if len(scenario.test_pose_deg) != robot.n_joints:
        refuse("[scenario] test_pose_deg", scenario.test_pose_deg, f"has "
               f"{len(scenario.test_pose_deg)} values, but {robot.mjcf_path.name} has "
               f"{robot.n_joints} joints", "give one value per joint, or add a 'test' keyframe "
               "to the model file")
    if not robot.prismatic.any():
        return np.deg2rad(np.asarray(scenario.test_pose_deg, dtype=float))
    return robot.from_table_units(scenario.test_pose_deg)


def _truth(scenario: Scenario, truth: TruthSpec, robot: RobotModel) -> TruthSpec:
    """How the simulated ``robot`` is drawn: ``truth`` with its deviating set in the robot's space
    (as the robot reads it, else the robot's identifiable geometric set) and its compliances
    checked against the robot's joints (None: the model file's; a file that states no stiffness is
    refused when the truth deflects, and rigid when it cannot).

    The robot's identifiable geometric set is found as the scenario measures: with the base frame
    unknown where the tracker reports in its own frame. A first joint's tilt then merges into the
    registration's, which the truth draws apart (0.5°, ten times the joints' spread), as the KR
    270's ``geometric12`` holds lengths and zero offsets and no tilt of A1; what the tilt would
    add under the arm's weight is a stated unmodelled error (docs/cell.md, "The cell on any
    robot")."""
    compliances = truth.compliances_rad_per_Nm
    if compliances is not None and len(compliances) != robot.n_joints:
        refuse("[truth] compliances_rad_per_Nm", compliances, f"has {len(compliances)} values, "
               f"but {robot.mjcf_path.name} has {robot.n_joints} joints",
               "give one per joint, or [] for the model file's")
    if compliances is None and not robot.stiffness_stated:
        if scenario.loaded or truth.gravity:
            robot.require_stiffness(
                f"scenario '{scenario.name}' (its simulated robot deflects under "
                f"{'loads' if scenario.loaded else 'its weight'}, and [truth] "
                f"compliances_rad_per_Nm gives none)")
        truth = dataclasses.replace(truth, compliances_rad_per_Nm=(0.0,) * robot.n_joints)
    if not truth.deviating.strip():
        return truth
    deviating, _ = read_selection("[truth] deviating", truth.deviating, robot)
    if deviating is not None:
        if deviating.mask("compliance").any():
            refuse("[truth] deviating", truth.deviating,
                   f"lists compliances ({', '.join(deviating.compliances.names)})",
                   "set the true compliances with compliances_rad_per_Nm instead")
        if deviating.mask("mass").any():
            refuse("[truth] deviating", truth.deviating,
                   f"lists the masses' sag ({', '.join(deviating.masses.names)})",
                   "set the true masses with [truth] mass_scale instead")
        return truth
    frames = scenario.tracker.in_tracker_frame
    deviating = identifiable_set(robot, geometric=True, compliances=False, frames=frames)
    names = [s.name for s in deviating.specs if s.kind != "frame"]
    return dataclasses.replace(truth, deviating="+".join(names))
