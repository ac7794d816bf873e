"""The minimal set checked on the measured poses: what axis sweeps cannot see is named, and
merged or refused, before any solve."""

from __future__ import annotations

import numpy as np
import pytest

from testbed.cli import identify as identify_command
from testbed.errors import IdentifiabilityError
from testbed.estimator.estimator_model import EstimatorModel
from testbed.estimator.identification import identify
from testbed.estimator.identified_model_file import read_identified_model
from testbed.estimator.minimal_set import identifiable_set
from testbed.pose_set import POSITION_COLUMNS, PoseSet
from testbed.resolution import resolve
from testbed.robot.parameters import Deviation
from testbed.robot.robot_model import KR270_MJCF, load_robot
from testbed.robot.wrench import Wrench
from testbed.truth.laser_tracker import LaserTracker
from testbed.truth.simulated_robot import SimulatedRobot
from testbed.truth.true_robot import TrueRobot

HOME_DEG = (0.0, -90.0, 90.0, 0.0, 0.0, 0.0)


def sweeps(robot, still=()):
    """Six poses per joint from 60 % of its lower to 60 % of its upper limit, from home (within
    the limits); the joints in ``still`` are not swept."""
    home = np.deg2rad(HOME_DEG)
    poses = []
    for joint in (j for j in range(6) if j not in still):
        for value in np.linspace(0.6 * robot.lower_rad[joint], 0.6 * robot.upper_rad[joint], 6):
            pose = home.copy()
            pose[joint] = value
            poses.append(np.clip(pose, robot.lower_rad, robot.upper_rad))
    return PoseSet(np.array(poses), Wrench.zero((len(poses),)))


def measured(scenario, plan, seed=3):
    """The plan measured on a truth drawn from the scenario, with the tracker's noise."""
    rng = np.random.default_rng(seed)
    truth = TrueRobot.draw(rng, scenario.truth, scenario.robot)
    return LaserTracker(0.03).measure(SimulatedRobot(truth, scenario.robot), plan, rng)


@pytest.fixture(scope="module")
def geometric():
    return resolve("geometric", load_robot(KR270_MJCF))


def test_sweeps_that_never_turn_joint_4_are_refused_naming_a3_and_the_joint(geometric):
    plan = sweeps(geometric.robot, still=(3,))
    table = measured(geometric, plan)
    with pytest.raises(IdentifiabilityError) as refused:
        identify(table, geometric)
    message = str(refused.value)
    assert "a3 merges into theta3, theta5, d4" in message
    assert f"{geometric.robot.joint_names[3]} (0 deg) hardly move" in message
    assert "unseen='merge'" in message


def test_merged_sweeps_fit_as_the_set_with_the_merged_parameter_held_at_nominal(geometric):
    plan = sweeps(geometric.robot, still=(3,))
    table = measured(geometric, plan)
    result = identify(table, geometric, unseen="merge")
    assert result.converged and "a3" not in result.parameters.names
    assert len(result.parameters) == len(geometric.parameters) - 1
    assert result.merged_at_poses == (("a3", "theta3 and theta5 and d4"),)
    assert set(result.combinations_at_poses) == {"theta3", "theta5", "d4"}
    # independent check: a fit of the full set with a3 held at its nominal value by hand gives
    # the same estimate (the merge is exactly a parameter held at nominal)
    reduced = [name for name in geometric.parameters.names if name != "a3"]
    by_hand = identify(table, reduced, robot=geometric.robot, sigma_mm=0.03)
    np.testing.assert_allclose(result.estimate, by_hand.estimate, rtol=0, atol=1e-9)
    # the residuals are the noise's: chi2/dof near 1 (90 coordinates, 8 parameters)
    assert 0.6 < result.chi2_per_dof < 1.5


def test_sweeps_that_see_everything_keep_the_set_and_the_estimate(geometric):
    table = measured(geometric, sweeps(geometric.robot))
    result = identify(table, geometric, unseen="merge")
    assert result.parameters == geometric.parameters and result.merged_at_poses == ()
    np.testing.assert_array_equal(result.estimate, identify(table, geometric).estimate)


def _with_smr_at(folder, x_mm):
    """The KR 270 with its SMR ``x_mm`` off the J6 axis (the file's is 100 mm)."""
    text = KR270_MJCF.read_text(encoding="utf-8")
    nominal = 'name="smr" pos="0.1 0 0.25"'
    assert nominal in text
    (folder / KR270_MJCF.name).write_text(text.replace(nominal, f'name="smr" pos="{x_mm / 1000} 0 '
                                                       f'0.25"'), encoding="utf-8")
    for item in KR270_MJCF.parent.iterdir():  # the meshes the model file names
        if item.name != KR270_MJCF.name:
            (folder / item.name).symlink_to(item)
    return load_robot(folder / KR270_MJCF.name)


def _table(robot, plan, truth_x, rng):
    """The plan measured on a truth deviating by ``truth_x`` (name: value), σ = 0.03 mm."""
    truth = TrueRobot(Deviation.from_dict(truth_x, robot.parameters), np.zeros(6))
    positions = SimulatedRobot(truth, robot).smr_positions_mm(plan)
    table = plan.to_frame(robot)
    noisy = positions + rng.normal(0.0, 0.03, positions.shape)
    for column, values in zip(POSITION_COLUMNS, noisy.T, strict=True):
        table[column] = values
    return table


@pytest.mark.parametrize(("smr_x_mm", "still", "unseen"), [
    (100.0, (5,), ("j5.y_mm", "j6.z_mm", "j6.rot_z_rad")),  # joint 6 never swept
    (0.0, (5,), ("j5.z_mm", "j5.rot_z_rad")),  # the SMR on the J6 axis, J6 never swept
])
def test_sweeps_that_never_turn_joint_6_are_named_and_merged_never_a_failed_solve(
        tmp_path, smr_x_mm, still, unseen):
    robot = _with_smr_at(tmp_path, smr_x_mm)
    params = identifiable_set(robot, geometric=True, compliances=False)
    plan = sweeps(robot, still)
    model = EstimatorModel.nominal(params, robot)
    _, b = model.predict_with_jacobian(np.zeros(len(params)), plan.q_rad, plan.wrench)
    # the rank deficit found independently of the order of preference: the singular values
    singular = np.linalg.svd(b.reshape(-1, len(params)) / np.linalg.norm(
        b.reshape(-1, len(params)), axis=0), compute_uv=False)
    assert np.sum(singular < 1e-6 * singular[0]) == len(unseen)
    table = _table(robot, plan, {"theta2": 2e-4, "a2": 0.3, "j6.x_mm": 0.2},
                   np.random.default_rng(4))
    with pytest.raises(IdentifiabilityError) as refused:
        identify(table, params, robot=robot, sigma_mm=0.03)
    assert all(f"{name} merges into" in str(refused.value) for name in unseen)
    if still:
        assert f"{robot.joint_names[5]} (0 deg) hardly move" in str(refused.value)
    result = identify(table, params, robot=robot, sigma_mm=0.03, unseen="merge")
    assert result.converged and tuple(name for name, _ in result.merged_at_poses) == unseen
    assert len(result.parameters) == len(params) - len(unseen)
    assert 0.6 < result.chi2_per_dof < 1.5  # the residuals are the tracker's noise


def test_the_identify_command_refuses_or_merges_and_writes_the_merge(geometric, tmp_path,
                                                                     capsys):
    table = measured(geometric, sweeps(geometric.robot, still=(3,)))
    path = tmp_path / "sweeps.csv"
    table.to_csv(path, index=False)
    out = tmp_path / "identified.csv"
    argv = ["--measurements", str(path), "--scenario", "geometric", "--out", str(out)]
    assert identify_command.main(argv) == 2
    assert "a3 merges into theta3, theta5, d4" in capsys.readouterr().err and not out.exists()
    assert identify_command.main(argv + ["--merge-unseen"]) == 0
    printed = capsys.readouterr().out
    assert "merged (the measurements see only the combinations below): a3 into theta3" in printed
    model = read_identified_model(out)
    assert model.merged == (("a3", "theta3 and theta5 and d4"),)
    assert "a3" not in model.parameters.names
    combination = dict(zip(model.parameters.names, model.combinations, strict=True))["theta3"]
    assert combination.startswith("theta3 ") and "a3" in combination
