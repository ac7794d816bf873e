"""A scenario resolved on any robot: the KR 270's numbers as the scenario states them, another
robot's scaled or its own.

References: the scenario's own fields read in the KR 270's parameter space
(:func:`testbed.robot.parameters.parameter_set`) and converted from [deg], the robots' files
(keyframes, ratings, reaches) and the minimal sets of :mod:`testbed.estimator.minimal_set`.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from robot_files import ASSET_ARMS, write_test_arm

from testbed.errors import InputError, ModelFileError
from testbed.estimator.minimal_set import identifiable_set, minimal_of
from testbed.resolution import resolve
from testbed.robot.parameters import parameter_set
from testbed.robot.robot_model import load_robot
from testbed.scenario import SCENARIOS, Constraints, TruthSpec, get_scenario

UR5E, IIWA = (load_robot(ASSET_ARMS[name]) for name in ("ur5e", "iiwa14"))


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_on_the_kr270_every_value_is_the_scenarios_own(robot, name):
    scenario = get_scenario(name)
    resolved = resolve(scenario, robot)
    expected = parameter_set(scenario.parameters)
    if scenario.minimal_set:  # the cell: the factorisation's minimal set of the named candidates
        expected = minimal_of(robot, expected, scenario.max_force_N).identifiable
        assert len(expected) < len(parameter_set(scenario.parameters))
    assert resolved.parameters.names == expected.names
    assert (resolved.reduction is None) == (not scenario.minimal_set)
    assert np.array_equal(resolved.test_pose_rad, np.deg2rad(scenario.test_pose_deg))
    assert np.array_equal(resolved.test_force_N, scenario.test_force_N)
    assert resolved.max_force_N == scenario.max_force_N
    assert resolved.constraints == scenario.constraints
    assert resolved.truth == scenario.truth
    assert resolved.scenario is scenario and resolved.robot is robot
    assert resolved.as_scenario() == scenario  # what config.toml records: the scenario as given


def test_a_resolved_scenario_cannot_be_changed(robot):
    resolved = resolve("combined", robot)
    with pytest.raises(dataclasses.FrozenInstanceError):
        resolved.max_force_N = 0.0
    with pytest.raises(ValueError, match="read-only"):
        resolved.test_pose_rad[0] = 1.0


@pytest.mark.parametrize("arm", [UR5E, IIWA], ids=["ur5e", "iiwa14"])
@pytest.mark.parametrize("name", list(SCENARIOS))
def test_on_another_robot_the_intent_is_made_identifiable(arm, name):
    scenario = resolve(name, arm)
    params = scenario.parameters
    rating = arm.rated_force_N
    expected = identifiable_set(arm, geometric=name != "elastostatic",
                                compliances=name != "geometric", max_force_N=rating,
                                frames=name == "cell")
    assert params.names == expected.names and params.space == arm.parameters
    assert scenario.max_force_N == (0.0 if name == "geometric" else rating)
    truth = scenario.truth
    # the cell's truth: the geometric set as the cell measures it (the base frame unknown, so
    # the first joint's tilts are the registration's), less the registration itself
    geometric = identifiable_set(arm, geometric=True, compliances=False, frames=name == "cell")
    deviating = [s.name for s in geometric.specs if s.kind != "frame"]
    assert truth.deviating == ("" if name == "elastostatic" else "+".join(deviating))
    assert name != "cell" or not any(n.startswith("j1.rot") for n in deviating)
    assert truth.compliances_rad_per_Nm is None  # the model file's


def test_another_robots_test_pose_is_its_test_keyframe_unless_the_scenario_gives_one():
    scenario = get_scenario("combined")
    np.testing.assert_array_equal(resolve(scenario, IIWA).test_pose_rad, IIWA.keyframes["test"])
    given = dataclasses.replace(scenario, test_pose_deg=(10.0, 20.0, 0.0, -60.0, 0.0, 45.0, 0.0))
    np.testing.assert_array_equal(resolve(given, IIWA).test_pose_rad,
                                  np.deg2rad([10.0, 20.0, 0.0, -60.0, 0.0, 45.0, 0.0]))
    six = dataclasses.replace(scenario, test_pose_deg=(0.0, -40.0, 70.0, 0.0, 60.0, 0.0))
    with pytest.raises(InputError, match=r"\[scenario\] test_pose_deg = .* has 6 values, but "
                                         r"iiwa14.xml has 7 joints"):
        resolve(six, IIWA)


def test_the_work_cell_and_the_loads_scale_to_the_robots_reach_and_rating(robot):
    scenario = get_scenario("combined")
    length, force = UR5E.reach_mm / robot.reach_mm, UR5E.rated_force_N / 2650.0
    assert UR5E.rated_force_N == pytest.approx(5 * 9.81) and IIWA.rated_force_N == pytest.approx(14 * 9.81)
    resolved = resolve(scenario, UR5E)
    cell = resolved.constraints
    assert cell.min_smr_height_mm == pytest.approx(300.0 * length, rel=1e-15)
    assert cell.min_smr_radius_mm == pytest.approx(800.0 * length, rel=1e-15)
    assert cell.max_force_N == UR5E.rated_force_N and cell.max_tool_tilt_deg == 30.0
    np.testing.assert_allclose(resolved.test_force_N, [0.0, 0.0, 1000.0 * force],
                               rtol=1e-15)
    assert 0.3 < length < 0.6  # an 850 mm arm next to a 2700 mm one (reach_mm are upper bounds)


def test_values_the_user_sets_are_used_as_given_on_another_robot():
    box = ((-500.0, -500.0, 0.0), (500.0, 500.0, 800.0))
    own = dataclasses.replace(
        get_scenario("combined"), max_force_N=30.0, test_force_N=(0.0, 0.0, 20.0),
        constraints=Constraints(min_smr_height_mm=100.0, workspace_box_mm=box, max_force_N=40.0),
        parameters="j2.k+j3.k+j2.offset_rad")
    resolved = resolve(own, UR5E)
    assert resolved.parameters.names == ("j2.offset_rad", "j2.k", "j3.k")
    cell = resolved.constraints
    assert (cell.min_smr_height_mm, cell.workspace_box_mm, cell.max_force_N) == (100.0, box, 40.0)
    assert cell.min_smr_radius_mm < 800.0  # left at the named scenario's: scaled
    assert resolved.max_force_N == 30.0
    np.testing.assert_array_equal(resolved.test_force_N, [0.0, 0.0, 20.0])


def test_a_robot_without_a_rating_refuses_scaled_loads_and_takes_a_geometric_scenario(tmp_path):
    arm = load_robot(write_test_arm(tmp_path))
    assert arm.rated_force_N is None
    with pytest.raises(InputError, match="gives no rated force.*testbed:rated_force_N"):
        resolve("combined", arm)
    assert resolve("geometric", arm).max_force_N == 0.0  # no loads: nothing to scale


@pytest.mark.parametrize("text", ["heavy", "-5", "0", "nan"])
def test_a_rated_force_that_is_no_positive_number_is_refused_when_the_file_is_loaded(tmp_path, text):
    path = write_test_arm(tmp_path)
    path.write_text(path.read_text().replace(
        "</mujoco>", f'<custom><text name="testbed:rated_force_N" data="{text}"/></custom></mujoco>'))
    with pytest.raises(ModelFileError, match=f"testbed:rated_force_N = '{text}' is not a positive"):
        load_robot(path)


@pytest.mark.parametrize(("arm", "change", "key", "problem"), [
    (UR5E, {"parameters": "paper9+j7.k"}, r"\[scenario\] parameters",
     "is not a parameter set of ur5e.xml"),
    (UR5E, {"max_force_N": 60.0}, r"\[scenario\] max_force_N", r"ur5e.xml is rated for 49.05 N"),
    (UR5E, {"test_force_N": (0.0, 0.0, 60.0)}, r"\[scenario\] test_force_N",
     "above the robot's rating"),
    (UR5E, {"constraints": Constraints(max_force_N=60.0)}, r"\[constraints\] max_force_N",
     "rated for"),
    (UR5E, {"truth": TruthSpec(compliances_rad_per_Nm=(1e-6,) * 7)},
     r"\[truth\] compliances_rad_per_Nm", "has 7 values, but ur5e.xml has 6 joints"),
    (IIWA, {"truth": TruthSpec(deviating="j7.x_mm+j7.k")}, r"\[truth\] deviating",
     r"lists compliances \(j7.k\)"),
], ids=["unknown-name", "force-above-rating", "test-force-above-rating", "c2-above-rating",
        "compliance-count", "deviating-compliance"])
def test_what_does_not_fit_the_robot_is_refused_naming_the_key(arm, change, key, problem):
    scenario = dataclasses.replace(get_scenario("combined"), **change)
    with pytest.raises(InputError, match=f"{key} = .*{problem}"):
        resolve(scenario, arm)


@pytest.mark.parametrize("arm", [UR5E, IIWA], ids=["ur5e", "iiwa14"])
@pytest.mark.parametrize("name", list(SCENARIOS))
def test_the_scenario_as_it_ran_resolves_again_to_the_same_values(arm, name):
    """What a results folder records (``as_scenario``) reads back to the values that ran, bit for
    bit, and states them: the robot's own selection, its test keyframe in [deg], the scaled loads."""
    resolved = resolve(name, arm)
    recorded = resolved.as_scenario()
    again = resolve(recorded, arm)
    assert again.parameters == resolved.parameters and again.merges == resolved.merges
    assert np.array_equal(again.test_pose_rad, resolved.test_pose_rad)
    assert np.array_equal(again.test_force_N, resolved.test_force_N)
    assert again.max_force_N == resolved.max_force_N == recorded.max_force_N
    assert again.constraints == resolved.constraints == recorded.constraints
    assert again.truth == resolved.truth == recorded.truth
    arm.parameter_set(recorded.parameters)  # the robot's own names, not the KR 270's
    assert recorded.minimal_set and recorded.parameters != get_scenario(name).parameters
    np.testing.assert_allclose(np.deg2rad(recorded.test_pose_deg), arm.keyframes["test"],
                               rtol=0, atol=1e-15)


def test_a_keyframe_that_does_not_survive_degrees_resolves_again_to_itself():
    """The iiwa's test keyframe holds -0.4 rad, which [deg] and back turns into another float:
    the recorded pose is still read as the keyframe, bit for bit."""
    keyframe = IIWA.keyframes["test"]
    assert not np.array_equal(IIWA.from_table_units(IIWA.to_table_units(keyframe)), keyframe)
    recorded = resolve("combined", IIWA).as_scenario()
    assert np.array_equal(resolve(recorded, IIWA).test_pose_rad, keyframe)
