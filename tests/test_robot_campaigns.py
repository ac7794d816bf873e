"""A campaign of each robot shipped beside the KR 270 runs the whole loop, and its prediction holds.

The robot enters the campaign from the command line (``--robot``) or the TOML (``[robot] model``,
relative to the file's folder), is written back to ``config.toml`` as an absolute path, and a
model the testbed cannot use is refused before anything is read on it or written.
"""

from __future__ import annotations

import json
import shutil

import numpy as np
import pandas as pd
import pytest
from robot_files import ASSET_ARMS

from testbed.campaign.__main__ import main
from testbed.campaign.config import load_config
from testbed.robot.robot_model import KR270_MJCF, load_robot, model_label
from testbed.toml_io import read_toml

# Any plan of full rank tests the prediction: a few random plans instead of the planners' search
# (their own tests are the planners'), so that the campaign's time is the loop's, not the search's.
FEW_RANDOM_PLANS = '[plan]\nplanner = "random"\nsettings = { plans = 20, plans_per_task = 20 }\n'


@pytest.mark.parametrize("name", ["ur5e", "iiwa14"])
def test_quick_campaign_of_a_new_robot_predicts_its_monte_carlo_error(tmp_path, name):
    out, config = tmp_path / name, tmp_path / "few_plans.toml"
    config.write_text(FEW_RANDOM_PLANS)
    assert main(["--config", str(config), "--robot", str(ASSET_ARMS[name]), "--quick", "--trials",
                 "100", "--no-render", "--no-export", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    low, high = summary["rho0_ci95_mm"]
    assert low <= summary["rho0_predicted_mm"] <= high
    assert summary["error_after_mm"] < summary["error_before_mm"] / 10
    shipped = f"assets/{ASSET_ARMS[name].parent.name}/{ASSET_ARMS[name].name}"
    assert summary["robot"] == model_label(ASSET_ARMS[name]) == shipped
    n_joints = 7 if name == "iiwa14" else 6
    joints = [c for c in pd.read_csv(out / "plan.csv").columns if c.startswith("q")]
    assert joints == [f"q{j}_deg" for j in range(1, n_joints + 1)]
    # the identified set is the robot's own (generic names), twice as many equations as parameters
    assert summary["parameters"][0].startswith("j1.")
    assert 3 * summary["m"] >= 2 * len(summary["parameters"]) > 3 * 12
    assert read_toml(out / "config.toml")["robot"]["model"] == str(ASSET_ARMS[name])
    _check_config_records_what_ran(out, load_robot(ASSET_ARMS[name]), summary)


def _check_config_records_what_ran(out, robot, summary):
    """config.toml holds the combined scenario's values on the robot, not the KR 270's: the loads
    scaled by the file's rating, the cell by its reach, the file's test keyframe, the robot's own
    selection (whose minimal set is what the campaign identified), and it reads back to them."""
    written = read_toml(out / "config.toml")
    scenario, cell = written["scenario"], written["constraints"]
    rating, kr270 = robot.rated_force_N, load_robot(KR270_MJCF)
    assert scenario["max_force_N"] == rating != 2650.0
    assert scenario["test_force_N"] == pytest.approx([0.0, 0.0, 1000.0 * rating / 2650.0], rel=1e-15)
    assert cell["max_force_N"] == rating
    length = robot.reach_mm / kr270.reach_mm
    assert cell["min_smr_height_mm"] == pytest.approx(300.0 * length, rel=1e-15)
    assert cell["min_smr_radius_mm"] == pytest.approx(800.0 * length, rel=1e-15)
    np.testing.assert_allclose(scenario["test_pose_deg"], np.rad2deg(robot.keyframes["test"]),
                               rtol=1e-15, atol=1e-12)
    assert scenario["parameters"] == "placements+offsets+compliances" and scenario["minimal_set"]
    header = " ".join(line[2:] for line in (out / "config.toml").read_text().splitlines()
                      if line.startswith("# "))
    assert f"identifies {len(summary['parameters'])} parameters: " \
           f"{', '.join(summary['parameters'])}." in header
    again = load_config(out / "config.toml").resolved()
    assert again.parameters.names == tuple(summary["parameters"])
    assert again.max_force_N == rating and np.array_equal(again.test_pose_rad, robot.keyframes["test"])


def test_a_robot_named_in_the_toml_is_relative_to_its_folder_and_resumes(tmp_path, capsys):
    arm = tmp_path / "cell" / "arm"
    shutil.copytree(ASSET_ARMS["ur5e"].parent, arm)
    config = tmp_path / "cell" / "campaign.toml"
    config.write_text('[robot]\nmodel = "arm/ur5e.xml"\n[scenario]\nname = "geometric"\n'
                      + FEW_RANDOM_PLANS.replace("[plan]\n", "[plan]\nm = 12\n")
                      + '[validation]\ntrials = 20\n[run]\nworkers = 1\nrender = false\nexport = false\n')
    out = tmp_path / "out"
    assert main(["--config", str(config), "--out", str(out)]) == 0
    written = read_toml(out / "config.toml")["robot"]["model"]
    assert written == str((arm / "ur5e.xml").resolve())
    summary = json.loads((out / "summary.json").read_text())
    assert main(["--resume", "--out", str(out)]) == 0  # reads the robot back from config.toml
    assert json.loads((out / "summary.json").read_text()) == summary
    assert main(["--resume", "--robot", str(ASSET_ARMS["ur5e"]), "--out", str(out)]) == 2
    assert "drop --robot" in capsys.readouterr().err
    model = arm / "ur5e.xml"
    model.write_text(model.read_text() + "<!-- edited -->\n")  # loads alike, but is another file
    assert main(["--resume", "--out", str(out)]) == 2
    assert f"the robot's model file {model.resolve()} changed after the run started" in \
        capsys.readouterr().err


def test_a_model_the_testbed_cannot_use_is_refused_before_anything_is_written(tmp_path, capsys):
    model = tmp_path / "no_smr.xml"
    model.write_text(ASSET_ARMS["ur5e"].read_text().replace('site name="smr"', 'site name="target"'))
    out = tmp_path / "out"
    assert main(["--robot", str(model), "--quick", "--out", str(out)]) == 2
    assert "no site named 'smr'" in capsys.readouterr().err
    assert not out.exists()
    config = tmp_path / "c.toml"
    config.write_text('[robot]\nmodel = "missing.xml"\n')
    assert main(["--config", str(config), "--out", str(out)]) == 2
    assert f"model file {tmp_path / 'missing.xml'} does not exist" in capsys.readouterr().err
    assert not out.exists()
