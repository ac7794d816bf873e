"""``[tracker] transform = "FILE"``: the tracker's placement from a 4 x 4 file, and identify's own.

The file's convention is that of ``position_mm`` and ``rotation_deg`` (the tracker frame in the base
frame, p_B = T p_T); the rotations are built independently here with scipy (intrinsic "XYZ" Euler
angles: R = Rx(a) Ry(b) Rz(c)) and the inverses with numpy's general inverse. The round trip runs
``identify`` on noise-free readings of a misplaced tracker (tests/cell_truth.py) and reads the
registration it writes back as the next scenario's ``[tracker] transform``.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from cell_truth import WEIGHTLESS_TOML, cell_truth, loaded_poses, measurement_table
from scipy.spatial.transform import Rotation

from testbed.campaign.config import load_config
from testbed.cli import identify as identify_command
from testbed.errors import InputError
from testbed.estimator.identified_model_file import read_identified_model

HEAD_MM = np.array([3512.25, -1987.5, 1493.125])
ANGLES_DEG = np.array([1.5, -2.25, 30.0])


def rigid(angles_deg, position_mm) -> np.ndarray:
    """T = [[Rx Ry Rz, position], [0, 1]], the rotation from scipy."""
    transform = np.eye(4)
    transform[:3, :3] = Rotation.from_euler("XYZ", angles_deg, degrees=True).as_matrix()
    transform[:3, 3] = position_mm
    return transform


def write_config(folder, lines: str, tracker: str) -> str:
    path = folder / "cell.toml"
    path.write_text(WEIGHTLESS_TOML + "[tracker]\nframe = 'tracker'\n" + tracker + lines,
                    encoding="utf-8")
    return str(path)


def tracker_of(folder, text: str, tracker: str = "transform = 'placement.txt'\n"):
    """The ``[tracker]`` a scenario reads from a transform file of ``text`` beside its TOML."""
    (folder / "placement.txt").write_text(text, encoding="utf-8")
    return load_config(write_config(folder, "", tracker)).scenario.tracker


def rows(transform, separator=" ") -> str:
    return "\n".join(separator.join(repr(float(v)) for v in row) for row in transform) + "\n"


def test_four_rows_in_mm_give_the_placement_of_the_scipy_euler_angles(tmp_path):
    tracker = tracker_of(tmp_path, "# exported\n" + rows(rigid(ANGLES_DEG, HEAD_MM)))
    np.testing.assert_allclose(tracker.position_mm, HEAD_MM, rtol=0, atol=1e-9)
    np.testing.assert_allclose(tracker.rotation_rad, np.deg2rad(ANGLES_DEG), rtol=0, atol=1e-12)


def test_the_inverse_in_metres_one_row_after_a_frame_name_gives_the_same_placement(tmp_path):
    base_in_tracker = np.linalg.inv(rigid(ANGLES_DEG, HEAD_MM))
    base_in_tracker[:3, 3] /= 1000.0
    line = "Robot Base, " + ", ".join(repr(float(v)) for v in base_in_tracker.ravel()) + ",\n"
    tracker = tracker_of(tmp_path, "units: m\ndirection: base_to_tracker\n" + line)
    np.testing.assert_allclose(tracker.position_mm, HEAD_MM, rtol=0, atol=1e-9)
    np.testing.assert_allclose(tracker.rotation_rad, np.deg2rad(ANGLES_DEG), rtol=0, atol=1e-12)


def test_six_printed_digits_are_accepted_and_made_a_rotation(tmp_path):
    printed = "\n".join(", ".join(f"{v:.6f}" for v in row) for row in rigid(ANGLES_DEG, HEAD_MM))
    tracker = tracker_of(tmp_path, printed + "\n")
    np.testing.assert_allclose(tracker.rotation, rigid(ANGLES_DEG, HEAD_MM)[:3, :3], rtol=0,
                               atol=2e-6)
    assert np.max(np.abs(tracker.rotation.T @ tracker.rotation - np.eye(3))) < 1e-14


def test_a_transform_identify_writes_reads_back_as_the_placement_it_found(robot, tmp_path, capsys):
    truth = cell_truth(robot)
    poses = loaded_poses(robot, 40, seed=1)
    measurements = tmp_path / "measurements.csv"
    measurement_table(poses, truth.tracker_mm(poses), robot).to_csv(measurements, index=False)
    config = tmp_path / "weightless.toml"
    config.write_text(WEIGHTLESS_TOML, encoding="utf-8")
    out = tmp_path / "identified.csv"
    assert identify_command.main(["--measurements", str(measurements), "--config", str(config),
                                  "--out", str(out)]) == 0
    written = tmp_path / "identified-registration.txt"
    assert f"wrote {out} and {written}" in capsys.readouterr().out
    found = read_identified_model(out).registration.transform  # the base frame in the tracker's
    tracker = load_config(write_config(tmp_path, "", f"transform = '{written.name}'\n")).scenario.tracker
    expected = np.linalg.inv(found)
    np.testing.assert_allclose(tracker.position_mm, expected[:3, 3], rtol=0, atol=1e-9)
    angles = Rotation.from_matrix(expected[:3, :3]).as_euler("XYZ")
    np.testing.assert_allclose(tracker.rotation_rad, angles, rtol=0, atol=1e-9)
    # and it is where the simulated tracker stood, but for the part merged into d1 and θ1
    np.testing.assert_allclose(expected, truth.merged @ np.linalg.inv(truth.transform), rtol=0,
                               atol=1e-8)


def test_identify_refuses_a_registration_file_in_the_base_frame(tmp_path):
    with pytest.raises(InputError, match="frame is 'base'.*drop the option"):
        identify_command.main.__wrapped__(
            ["--measurements", str(tmp_path / "m.csv"), "--scenario", "geometric", "--out",
             str(tmp_path / "identified.csv"), "--registration-out", str(tmp_path / "r.txt")])


GOOD = rigid(ANGLES_DEG, HEAD_MM)


def scaled(factor):
    out = GOOD.copy()
    out[:3, :3] *= factor
    return out


def reflected():
    out = GOOD.copy()
    out[:3, 2] *= -1.0
    return out


def in_metres():
    out = GOOD.copy()
    out[:3, 3] /= 1000.0
    return out


def with_entry(i, j, value):
    out = GOOD.copy()
    out[i, j] = value
    return out


@pytest.mark.parametrize(("text", "problem", "fix"), [
    (rows(GOOD[:3]), r"not a 4 x 4 matrix \(rows of \[4, 4, 4\]", "write four rows of four"),
    (rows(GOOD.T), r"last row .* is not \[0 0 0 1\]", "translation in the last column"),
    (rows(with_entry(3, 0, 0.001)), r"last row .* is not \[0 0 0 1\]", "export the tracker"),
    (rows(scaled(1.0001)), r"not orthonormal \(\|RᵀR − I\| = 0.0002", "rigid best fit"),
    (rows(reflected()), "det −1, a reflection", "right-handed"),
    (rows(with_entry(0, 3, np.nan)), "non-finite", "16 finite numbers"),
    (rows(with_entry(0, 3, 9e4 * 1000)), "90000 m from the robot's base, beyond a laser tracker",
     "check the units"),
    (rows(in_metres()), "inside the robot's base", "units: m"),
    ("units: furlong\n" + rows(GOOD), "units = 'furlong' is not a length unit", "mm, cm, m"),
    ("direction: sideways\n" + rows(GOOD), "direction = 'sideways'", "tracker_to_base"),
    ("scale: 1\n" + rows(GOOD), "sets 'scale'", "the keys are units and direction"),
    (rows(GOOD).replace("1.0\n", "one\n"), "'one' is not a number", "16 numbers"),
])
def test_a_file_that_is_not_a_tracker_placement_is_refused_naming_the_file_value_and_fix(
        tmp_path, text, problem, fix):
    with pytest.raises(InputError) as caught:
        tracker_of(tmp_path, text)
    message = str(caught.value)
    assert str(tmp_path / "placement.txt") in message and str(tmp_path / "cell.toml") in message
    assert re.search(problem, message), message
    assert fix in message


@pytest.mark.parametrize("key", ["position_mm = [3500, -2000, 1500]", "rotation_deg = [0, 0, 0]"])
def test_a_transform_and_a_position_or_rotation_are_refused_together(tmp_path, key):
    with pytest.raises(InputError, match=rf"transform = 'placement.txt' and {key.split()[0]} both "
                                         rf"give the tracker's placement; keep one"):
        tracker_of(tmp_path, rows(GOOD), f"transform = 'placement.txt'\n{key}\n")


def test_an_unknown_tracker_key_is_refused_listing_transform_among_the_valid_ones(tmp_path):
    path = write_config(tmp_path, "", "transfrom = 'placement.txt'\n")
    with pytest.raises(InputError, match=r"unknown key 'transfrom' in \[tracker\]; valid keys are "
                                         r"frame, .*, elevation_range_deg, transform$"):
        load_config(path)


def test_a_missing_transform_file_is_refused_with_where_it_was_looked_for(tmp_path):
    path = write_config(tmp_path, "", "transform = 'nowhere.txt'\n")
    with pytest.raises(InputError, match=rf"{tmp_path / 'nowhere.txt'} does not exist; give the "
                                         "path of the transform file"):
        load_config(path)


def test_axes_turned_90_degrees_about_y_are_refused_where_the_angles_are_not_unique(tmp_path):
    with pytest.raises(InputError, match="turned 90° about y.*give the placement as position_mm"):
        tracker_of(tmp_path, rows(rigid([20.0, 90.0, 10.0], HEAD_MM)))
