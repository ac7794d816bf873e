"""identify in the tracker's frame → identified.csv → predict, against the truth at new poses.

The truth (tests/cell_truth.py): every identifiable geometric parameter of the cell deviates, the
SMR's centre is off by about 1 mm, the joints are compliant, and the tracker reads in its own frame
with the robot base 50 mm and 3° (about each axis) away from its nominal place. Noise-free
measurements of 40 loaded poses identify the cell's 22 parameters exactly; the identified model
then predicts 1,000 other loaded poses.

What is exactly reproducible:

- in the tracker's frame, the SMR's positions themselves: the merges are exact symmetries of
  position measurement (the base's z and d1 move the arm alike, so do the base's turn about z and
  θ1 under vertical loads, the SMR's y and z and θ6, d6 with the SMR's x), so the identified model,
  whatever share of a merged pair it gives each member, reads what the tracker reads;
- in the robot's base frame, not the true positions: the identified robot carries the base's
  height in d1 and its turn about z in θ1. It is the true robot moved by D, the merged part of the
  misplacement (cell_truth.py), known from the true placement alone; the identified registration
  times D is the true one.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from cell_truth import cell_truth, loaded_poses, measurement_table, weightless_cell, weightless_config
from kr270 import on_kr270

from testbed.cli import identify as identify_command
from testbed.cli import predict as predict_command
from testbed.estimator.identification import identify
from testbed.estimator.identified_model import IdentifiedModel
from testbed.estimator.identified_model_file import read_identified_model, write_identified_model
from testbed.pose_set import POSITION_COLUMNS
from testbed.scenario.tracker import xyz_angles, xyz_rotation
from testbed.truth.laser_tracker import LaserTracker

TOLERANCE_MM = 1e-6


@pytest.fixture(scope="module")
def cell(robot):
    truth = cell_truth(robot)
    fit, new = loaded_poses(robot, 40, seed=1), loaded_poses(robot, 1000, seed=2)
    return {"truth": truth, "fit": fit, "new": new,
            "table": measurement_table(fit, truth.tracker_mm(fit), robot),
            "tracker": truth.tracker_mm(new), "merged_base": truth.merged_base_mm(new),
            "base": truth.base_mm(new)}


@pytest.fixture(scope="module")
def identified(cell, robot, tmp_path_factory):
    """The model identified in-process, written to identified.csv and read back."""
    scenario = on_kr270(weightless_cell())
    result = identify(cell["table"], scenario)
    path = tmp_path_factory.mktemp("identified") / "identified.csv"
    write_identified_model(path, IdentifiedModel.of(result, scenario))
    return result, path


def test_the_identified_model_predicts_the_truth_at_new_poses_in_both_frames(cell, identified):
    result, path = identified
    model = read_identified_model(path)
    assert result.rms_mm < 1e-9 and len(model.parameters) == 22
    tracker = model.predict_mm(cell["new"], "tracker")
    assert np.max(np.abs(tracker - cell["tracker"])) < TOLERANCE_MM
    base = model.predict_mm(cell["new"], "base")
    assert np.max(np.abs(base - cell["merged_base"])) < TOLERANCE_MM
    # the merged components are not small: the base frame's positions are not the true ones
    assert np.median(np.linalg.norm(base - cell["base"], axis=1)) > 40.0


def test_the_registration_found_is_the_true_one_but_for_the_merged_components(cell, identified):
    model = read_identified_model(identified[1])
    registration = model.registration
    truth = cell["truth"]
    np.testing.assert_allclose(registration.transform @ truth.merged, truth.transform, rtol=0,
                               atol=1e-9)
    assert registration.held == ("base.z_mm", "base.rot_z_rad")
    assert dict(model.merged)["base.z_mm"] == "d1"
    assert dict(model.merged)["base.rot_z_rad"] == "theta1"
    six = registration.six
    rebuilt = xyz_rotation(np.deg2rad([six["rot_x_deg"], six["rot_y_deg"], six["rot_z_deg"]]))
    np.testing.assert_allclose(rebuilt, registration.transform[:3, :3], rtol=0, atol=1e-14)
    assert [six[k] for k in ("x_mm", "y_mm", "z_mm")] == registration.transform[:3, 3].tolist()


def test_the_truths_tracker_at_the_true_placement_reads_what_the_test_converts_to(cell):
    truth = cell["truth"]
    tracker = LaserTracker(0.0, frame="tracker", placement=truth.placement)
    np.testing.assert_allclose(tracker.in_own_frame(cell["base"]), cell["tracker"], rtol=0,
                               atol=1e-9)


def test_xyz_angles_invert_xyz_rotation(rng):
    angles = rng.uniform(-1.5, 1.5, (200, 3))
    found = np.array([xyz_angles(r) for r in xyz_rotation(angles)])
    np.testing.assert_allclose(found, angles, rtol=0, atol=1e-12)


def test_identified_csv_round_trips_to_the_same_model_and_the_same_bytes(identified, tmp_path):
    path = identified[1]
    model = read_identified_model(path)
    again = tmp_path / "again.csv"
    write_identified_model(again, model)
    assert again.read_bytes() == path.read_bytes()
    result = identified[0]
    assert model.parameters.names == result.parameters.names
    np.testing.assert_array_equal(model.estimate, result.estimate)
    np.testing.assert_array_equal(model.std, result.std)
    assert model.combinations[model.parameters.index("d1")] == "d1 + base.z_mm"
    assert (model.frame_name, model.frame_position_mm) == ("tracker", (3500.0, -2000.0, 1500.0))
    assert model.robot_label == "" and model.scenario == "cell"


def test_the_commands_identify_and_predict_reproduce_the_truth(cell, robot, tmp_path, capsys):
    measurements, out = tmp_path / "measurements.csv", tmp_path / "identified.csv"
    cell["table"].to_csv(measurements, index=False)
    poses = tmp_path / "poses.csv"
    cell["new"].to_frame(robot).to_csv(poses, index=False)
    config = weightless_config(tmp_path)
    assert identify_command.main(["--measurements", str(measurements), "--config", config,
                                  "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "registration found" in printed and "base.z_mm (merged into d1)" in printed
    for frame, expected in (("tracker", cell["tracker"]), ("base", cell["merged_base"])):
        predicted = tmp_path / f"{frame}.csv"
        assert predict_command.main(["--identified", str(out), "--poses", str(poses), "--frame",
                                     frame, "--out", str(predicted)]) == 0
        table = pd.read_csv(predicted)
        assert list(table.columns) == [*robot.joint_columns, "fx_N", "fy_N", "fz_N", "mx_Nm",
                                       "my_Nm", "mz_Nm", *POSITION_COLUMNS, "frame", "std_x_mm",
                                       "std_y_mm", "std_z_mm", "radius_95_mm", "covariance",
                                       "model_error_mm"]
        assert set(table["frame"]) == {frame}
        assert set(table["covariance"]) == {"stated"} and set(table["model_error_mm"]) == {0.0}
        assert np.max(np.abs(table[list(POSITION_COLUMNS)].to_numpy() - expected)) < TOLERANCE_MM
    default = tmp_path / "default.csv"
    assert predict_command.main(["--identified", str(out), "--poses", str(poses), "--out",
                                 str(default)]) == 0
    assert default.read_bytes() == (tmp_path / "tracker.csv").read_bytes()
