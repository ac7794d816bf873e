"""What a campaign sends back to the robot: the measuring program, the calibrated model and the
compensated commands in its folder and its report (tests/test_campaign.py: a campaign without
them)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from testbed.campaign.__main__ import main
from testbed.program.krl_syntax import check_module
from testbed.robot.robot_model import load_robot

Q = [f"q{i}_deg" for i in range(1, 7)]
LOADS = ["fx_N", "fy_N", "fz_N", "mx_Nm", "my_Nm", "mz_Nm"]
CONFIG = ('[scenario]\nname = "{scenario}"\n[plan]\nplanner = "random"\nm = 8\n'
          'settings = {{ plans = 20, plans_per_task = 20 }}\n[validation]\ntrials = 20\n'
          '[run]\nseed = 5\nworkers = 1\nrender = false\n')


@pytest.fixture(scope="module")
def campaigns(tmp_path_factory):
    runs = {}

    def run(scenario: str):
        if scenario not in runs:
            root = tmp_path_factory.mktemp(scenario)
            (root / "c.toml").write_text(CONFIG.format(scenario=scenario))
            assert main(["--config", str(root / "c.toml"), "--out", str(root / "out")]) == 0
            runs[scenario] = root / "out"
        return runs[scenario]

    return run


@pytest.mark.parametrize("scenario", ["cell", "combined"])
def test_the_campaign_writes_its_plan_as_a_measuring_program_in_the_tours_order(campaigns, scenario):
    out = campaigns(scenario)
    summary = json.loads((out / "summary.json").read_text())
    program = summary["program"]
    plan = pd.read_csv(out / "plan.csv")
    assert sorted(program["order"]) == list(range(1, len(plan) + 1))  # every pose, once
    steps = pd.read_csv(out / "program" / "calib_tour.csv")
    poses = steps[steps["kind"] == "pose"]
    assert poses["plan_row"].tolist() == program["order"]
    assert steps["kind"].iloc[0] == steps["kind"].iloc[-1] == "home"
    # the program's angles and loads are the plan's, row for row (the CSV keeps 17 digits)
    np.testing.assert_allclose(poses[Q].to_numpy(), plan.loc[poses["plan_row"] - 1, Q].to_numpy(),
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(poses[LOADS].to_numpy(),
                               plan.loc[poses["plan_row"] - 1, LOADS].to_numpy(), rtol=0, atol=1e-12)
    # the time is the moves' plus a settling and a reading per pose
    per_pose = program["settle_s"] + program["measure_s"]
    assert program["measuring_s"] == pytest.approx(program["move_s"] + len(plan) * per_pose)
    assert program["move_s"] == pytest.approx(steps["move_s"].sum())
    expected = "the work cell" if scenario == "cell" else "the floor and the robot itself"
    assert program["checked_in"] == expected
    report = (out / "report.md").read_text()
    assert "## Measuring tour" in report
    assert "home → " + " → ".join(map(str, program["order"])) + " → home" in report


def test_the_kr270_campaign_program_is_a_krl_module_that_passes_the_syntax_check(campaigns):
    out = campaigns("cell")
    src = (out / "program" / "calib_tour.src").read_text()
    dat = (out / "program" / "calib_tour.dat").read_text()
    module = check_module(src, dat, "CALIB_TOUR", load_robot(None))
    assert not module.problems


def test_the_campaign_writes_the_calibrated_model_that_mujoco_and_pinocchio_load_as_identified(
        campaigns):
    """The files of calibrated/ put the smr where identified.csv predicts it, unloaded and without
    the weight (the combined scenario; the exporter's own tests check every kind of parameter, the
    weight's statics and loads at 1,000 poses; here, that the campaign wires them)."""
    scenario = "combined"
    import mujoco
    import pinocchio

    from testbed.estimator.identified_model_file import read_identified_model
    from testbed.pose_set import PoseSet

    out = campaigns(scenario)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["calibrated"]["files"] == ["kr270_calibrated.xml", "kr270_calibrated_scene.xml",
                                              "kr270_calibrated.urdf"]
    assert summary["calibrated"]["refused"] == {}
    identified = read_identified_model(out / "identified.csv")
    assert identified.weight is None
    unloaded = pd.read_csv(out / "plan.csv").assign(**dict.fromkeys(LOADS, 0.0))
    unloaded.to_csv(out.parent / "unloaded.csv", index=False)  # no load, no deflection
    rigid = PoseSet.read_csv(out.parent / "unloaded.csv", identified.robot)
    expected = identified.predict_mm(rigid, frame="base")
    model = mujoco.MjModel.from_xml_path(str(out / "calibrated" / "kr270_calibrated.xml"))
    data = mujoco.MjData(model)
    site = model.site("smr").id
    pin_model = pinocchio.buildModelFromUrdf(str(out / "calibrated" / "kr270_calibrated.urdf"))
    pin_data = pin_model.createData()
    frame = pin_model.getFrameId("smr")
    for i, q in enumerate(rigid.q_rad):
        data.qpos[:6] = q
        mujoco.mj_kinematics(model, data)
        np.testing.assert_allclose(data.site_xpos[site] * 1000, expected[i], atol=1e-6)
        pinocchio.framesForwardKinematics(pin_model, pin_data, q)
        np.testing.assert_allclose(pin_data.oMf[frame].translation * 1000, expected[i], atol=1e-6)
    assert "## Calibrated model" in (out / "report.md").read_text()


@pytest.mark.parametrize("scenario", ["cell", "combined"])
def test_compensated_commands_land_the_true_robot_inside_the_predicted_interval(campaigns, scenario):
    out = campaigns(scenario)
    summary = json.loads((out / "summary.json").read_text())
    c = summary["compensation"]
    low, high = c["predicted_interval_mm"]
    assert c["reached"] >= 0.95 * c["targets"]
    assert low <= c["compensated_rms_mm"] <= high
    assert c["nominal_rms_mm"] > 10 * c["compensated_rms_mm"]
    # at the test pose the nominal commands land where the uncalibrated model errs, and the
    # compensated ones about where the calibrated model errs (at commands a degree or less away)
    test = c["test_pose"]
    assert test["nominal_mm"] == pytest.approx(summary["error_before_mm"], rel=1e-6)
    assert test["compensated_mm"] == pytest.approx(summary["error_after_mm"], rel=0.5)
    commands = pd.read_csv(out / "calibrated" / "compensated_test_pose.csv")
    assert commands["commands"].tolist() == ["nominal", "compensated"]
    np.testing.assert_allclose(commands[Q].to_numpy()[0], summary_test_pose_deg(out), atol=1e-9)
    assert "## Compensated commands on the true robot" in (out / "report.md").read_text()


def summary_test_pose_deg(out):
    """The test pose's joint values as config.toml gives them, [deg]."""
    import tomllib

    config = tomllib.loads((out / "config.toml").read_text())
    return np.asarray(config["scenario"]["test_pose_deg"], dtype=float)
