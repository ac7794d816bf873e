"""The main job end to end: quick campaigns, resume after an interruption, refused configurations."""

from __future__ import annotations

import json

import pytest

from testbed.campaign.__main__ import main
from testbed.campaign.config import load_config, merge
from testbed.campaign.folder import CampaignFolder, check_folder
from testbed.campaign.run import Campaign

SUMMARY_KEYS = {
    "rho0_predicted_mm", "rho0_empirical_mm", "rho0_ci95_mm", "rho0_ratio", "error_before_mm",
    "error_after_mm", "time_plan_s", "time_validate_s", "versions", "criteria", "conditioning",
}
FILES = ["config.toml", "truth.json", "plan.csv", "plan.json", "measurements.csv", "identified.csv",
         "mc_trials.csv", "summary.json", "report.md", "report.html"]

# Any plan of full rank runs the loop: a few random plans where a test is not about the search.
FEW_RANDOM_PLANS = '[plan]\nplanner = "random"\nsettings = { plans = 20, plans_per_task = 20 }\n'
QUICK = {"plan": {"settings": {"runs": 6, "evolution": {"generations": 8},
                               "descent": {"iterations": 50}}},
         "validation": {"trials": 200, "chunk_trials": 50}, "run": {"workers": 1, "render": False,
                                                                 "export": False}}


def quick_config(scenario: str, seed: int = 3):
    config = merge(load_config(None, scenario), QUICK)
    return config.replace("run", seed=seed)


@pytest.fixture(scope="module")
def quick_campaigns(tmp_path_factory):
    """Each scenario's quick campaign, run once for the module: its folder and returned summary."""
    runs = {}

    def run(scenario: str):
        if scenario not in runs:
            out = tmp_path_factory.mktemp("quick") / scenario
            runs[scenario] = out, Campaign(quick_config(scenario), check_folder(out, False)).run()
        return runs[scenario]

    return run


@pytest.mark.parametrize("scenario", ["geometric", "elastostatic", "combined"])
def test_quick_campaign_runs_end_to_end_and_its_prediction_holds(quick_campaigns, scenario):
    out, summary = quick_campaigns(scenario)
    for name in FILES:
        assert (out / name).is_file(), name
    saved = json.loads((out / "summary.json").read_text())
    assert SUMMARY_KEYS <= set(saved)
    low, high = saved["rho0_ci95_mm"]
    assert low <= saved["rho0_predicted_mm"] <= high
    assert saved["error_after_mm"] < saved["error_before_mm"] / 10
    assert summary == saved
    assert "ρ0 predicted" in (out / "report.md").read_text()
    assert "base64," in (out / "report.html").read_text()
    # [run] export = false (QUICK): nothing goes back to the robot, and the report says so
    assert not (out / "program").exists() and not (out / "calibrated").exists()
    assert "No measuring program was written: not asked for" in (out / "report.md").read_text()
    assert "No calibrated model files were written." in (out / "report.md").read_text()


def test_command_line_quick_campaign_renders_snapshots(tmp_path, capsys):
    out = tmp_path / "cli"
    assert main(["--config", write_config(tmp_path, FEW_RANDOM_PLANS), "--quick", "--m", "6",
                 "--trials", "50", "--workers", "1", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "rho0 predicted" in printed and "95 % interval" in printed
    sheet = out / "snapshots" / "contact_sheet.png"
    if (out / "snapshots" / "pose_01.png").is_file():  # rendering works on this machine
        assert sheet.is_file() and len(list((out / "snapshots").glob("pose_*.png"))) == 6


def write_config(tmp_path, text: str):
    path = tmp_path / "c.toml"
    path.write_text(text)
    return str(path)


@pytest.mark.parametrize(
    ("toml", "message"),
    [
        ("[plan]\nplaner = 'hybrid'\n", "unknown key 'planer' in [plan]; valid keys are planner, m"),
        ("[scenario]\nsigma_mm = -0.01\n", "[scenario] sigma_mm = -0.01 must be a finite number > 0"),
        ("[plan]\nm = 2\n", "use m >= 5"),  # the default scenario, combined, has 14 parameters
        ("[plan]\nplanner = 'annealing'\n", "unknown planner 'annealing'; choose one of"),
        ("[plot]\nx = 1\n", "unknown section [plot]"),
        ("[plan]\nsettings = { rns = 3 }\n",
         "unknown setting 'rns' in [plan.settings]; valid settings are runs"),
    ],
)
def test_bad_configuration_is_refused_before_any_work(tmp_path, capsys, toml, message):
    out = tmp_path / "out"
    assert main(["--config", write_config(tmp_path, toml), "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_existing_folder_that_is_not_a_campaign_is_refused_and_kept(tmp_path, capsys):
    out = tmp_path / "precious"
    out.mkdir()
    (out / "thesis.tex").write_text("keep me")
    assert main(["--quick", "--out", str(out)]) == 2
    assert "exists and is not a campaign; nothing was overwritten" in capsys.readouterr().err
    assert [p.name for p in out.iterdir()] == ["thesis.tex"]


def test_resume_of_a_folder_without_a_campaign_is_refused(tmp_path, capsys):
    assert main(["--resume", "--out", str(tmp_path)]) == 2
    assert "has no campaign.json" in capsys.readouterr().err


def test_resolved_configuration_is_written_back_and_reads_the_same(quick_campaigns):
    folder = CampaignFolder(quick_campaigns("geometric")[0])
    config = quick_config("geometric")
    again = load_config(folder.config)
    assert again.plan.settings["runs"] == 6 and again.plan.settings["evolution"]["generations"] == 8
    assert again.robot.model == ""  # the default robot stays the default, on any machine
    assert again.replace("plan", settings={}) == config.replace("plan", settings={})


def test_an_unmodelled_gravity_study_stops_at_identification_unless_accepted(tmp_path, capsys):
    """A truth that weighs, a model that does not: refused by default (the residuals say the model
    misses something); with ``[validation] accept_residuals`` the campaign runs and its report
    says by how much the prediction fails."""
    study = ("[scenario]\nname = 'combined'\n[truth]\ngravity = true\n" + FEW_RANDOM_PLANS
             + "[validation]\ntrials = 40\n[run]\nrender = false\nexport = false\n")
    argv = ["--quick", "--m", "8", "--workers", "1"]
    refused = tmp_path / "refused"
    assert main(["--config", write_config(tmp_path, study), *argv, "--out", str(refused)]) == 2
    assert "the residuals cannot come from the tracker's noise" in capsys.readouterr().err
    accepted = tmp_path / "accepted"
    toml = study.replace("trials = 40\n", "trials = 40\naccept_residuals = true\n")
    assert main(["--config", write_config(tmp_path, toml), *argv, "--out", str(accepted)]) == 0
    assert "warning:" in capsys.readouterr().err
    summary = json.loads((accepted / "summary.json").read_text())
    assert summary["rho0_ratio"] > 10 and not summary["predicted_inside_ci95"]
    report = (accepted / "report.md").read_text()
    assert f"is {summary['rho0_ratio']:.3g} times the prediction" in report
