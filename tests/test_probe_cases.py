"""The probe's bad inputs and faults (issue 19): each refused before work, naming the value and the
fix, or handled correctly. One test per case, in-process and small: a campaign here is the geometric
scenario with a random planner's 300 plans and 20 Monte-Carlo trials, in one process.
"""

from __future__ import annotations

import json
import shutil
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from testbed.errors import InputError, WorkerError

EXAMPLE = Path(__file__).resolve().parents[1] / "results" / "example-geometric"
SMALL_CAMPAIGN = """\
[scenario]
name = "geometric"
[plan]
planner = "random"
settings = { plans = 300, plans_per_task = 100 }
[validation]
trials = 20
chunk_trials = 10
[run]
seed = 7
workers = 1
"""


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


class Stop(KeyboardInterrupt):
    """Ends a campaign at a chosen point, as Ctrl-C would."""


# 1 ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("command", ["identify", "measure", "validate"])
@pytest.mark.parametrize("sigma", ["inf", "nan", "-0.1"])
def test_a_sigma_that_is_not_a_finite_length_is_refused_by_every_command_before_work(
        tmp_path, capsys, command, sigma):
    from testbed.__main__ import main

    out = tmp_path / "out.csv"
    table = {"identify": ["--measurements", str(EXAMPLE / "measurements.csv")]}.get(
        command, ["--plan", str(EXAMPLE / "plan.csv"), "--seed", "1"])
    status = main([command, *table, "--scenario", "geometric", "--out", str(out),
                   "--sigma-mm", sigma])
    err = capsys.readouterr().err
    assert status == 2
    assert f"argument --sigma-mm: the tracker's sigma_mm must be finite and >= 0 [mm], got " \
           f"'{sigma}'; give the tracker's noise per coordinate" in err
    assert not out.exists()


# 2 ------------------------------------------------------------------------------------------------


def test_validate_refuses_a_truth_file_far_outside_the_scenarios_spread(tmp_path, capsys):
    from testbed.cli.validate import main

    truth = json.loads((EXAMPLE / "truth.json").read_text())
    truth["deviation"]["a2_mm"] += 1e6  # identifies as well as 0.5 mm off: a "yes" that tests nothing
    far = write(tmp_path / "far.json", json.dumps(truth))
    out = tmp_path / "mc.csv"
    status = main(["--plan", str(EXAMPLE / "plan.csv"), "--scenario", "geometric", "--trials", "20",
                   "--seed", "1", "--out", str(out), "--truth", str(far)])
    err = capsys.readouterr().err
    assert status == 2
    assert f"{far}: deviation.a2 deviates by 1e+06 mm" in err
    assert "[truth] length_std_mm" in err and "at most 10 mm" in err
    assert not out.exists()


def test_a_validation_on_a_truth_out_of_the_trackers_reach_fails_instead_of_saying_yes(
        tmp_path, robot):
    """Past the command's check, the logic: the SMR of a robot with a 1 km link is out of any
    tracker's reach, so no trial can measure it (the answer "inside the interval: yes" came from
    trials the simulated tracker could never have made)."""
    from testbed.pose_set import PoseSet
    from testbed.resolution import resolve
    from testbed.truth.laser_tracker import LaserTracker
    from testbed.truth.simulated_robot import SimulatedRobot
    from testbed.truth.true_robot import TrueRobot
    from testbed.validation.monte_carlo import validate_plan

    truth = json.loads((EXAMPLE / "truth.json").read_text())
    truth["deviation"]["a2_mm"] += 1e6
    far = TrueRobot.read_json(write(tmp_path / "far.json", json.dumps(truth)), robot)
    geometric = resolve("geometric", robot)
    plan = PoseSet.read_csv(EXAMPLE / "plan.csv", robot)
    with pytest.raises(InputError, match=r"the true SMR lies up to 10\d\d(\.\d+)? m from the "
                                         r"tracker head, beyond a laser tracker's range \(80 m\)"):
        validate_plan(plan, geometric, SimulatedRobot.with_cell_loads(far, robot),
                      LaserTracker.for_scenario(geometric, far.tracker), trials=2)


def test_every_truth_a_scenario_draws_lies_within_the_spread_check(robot):
    from testbed.resolution import resolve
    from testbed.truth.true_robot import TrueRobot
    from testbed.truth.truth_spread import SPREAD_LIMIT, check_truth_within_spread

    cell = resolve("cell", robot)  # the one whose truth misplaces the tracker and the SMR
    spec = cell.truth
    for seed in range(50):
        truth = TrueRobot.draw(np.random.default_rng(seed), spec, robot, cell.tracker)
        check_truth_within_spread(truth, spec, cell.tracker, f"seed {seed}")
    wider = TrueRobot.draw(np.random.default_rng(0), spec, robot, cell.tracker)
    wider.tracker.position_mm[0] += 1.1 * SPREAD_LIMIT * np.sqrt(3) * spec.registration_std_mm
    with pytest.raises(InputError, match=r"the tracker's position .* \[truth\] registration_std_mm"):
        check_truth_within_spread(wider, spec, cell.tracker, "moved")


def test_the_simulated_tracker_refuses_an_smr_beyond_its_range_instead_of_measuring_it():
    from testbed.scenario.tracker import TRACKER_RANGE_MM, TrackerSpec
    from testbed.truth.laser_tracker import LaserTracker, TrackerPlacement

    tracker = LaserTracker(placement=TrackerPlacement.nominal(TrackerSpec()))
    head = np.asarray(TrackerSpec().position_mm)
    inside = head + [TRACKER_RANGE_MM - 1.0, 0.0, 0.0]
    assert tracker.observe(inside[None], np.random.default_rng(0)).shape == (1, 3)
    with pytest.raises(InputError, match=r"up to 1000 m from the tracker head, beyond .* \(80 m\)"):
        tracker.observe(np.array([inside, head + [1e6, 0.0, 0.0]]), np.random.default_rng(0))


# 3 ------------------------------------------------------------------------------------------------


def test_rotation_angles_beyond_one_turn_are_refused_naming_the_key(tmp_path):
    from testbed.campaign.config import load_config

    def tracker_turned(angle: str) -> Path:
        return write(tmp_path / "c.toml", f"[tracker]\nrotation_deg = [{angle}, 0, 0]\n")

    assert load_config(tracker_turned("-360"), "geometric").scenario.tracker.rotation_rad[0] == \
        pytest.approx(-2 * np.pi)
    with pytest.raises(InputError, match=r"\[tracker\] rotation_deg = \[1e\+20, 0, 0\] has an "
                                         r"angle beyond one turn .* within \[-360, 360\] deg"):
        load_config(tracker_turned("1e20"), "geometric")
    from testbed.scenario.cell_spec import Box

    with pytest.raises(InputError, match=r"box 'table' rotation_deg = \[0, 720, 0\]"):
        Box("table", (0, 0, 0), (1, 1, 1), (0.0, np.deg2rad(720.0), 0.0))


# 4 ------------------------------------------------------------------------------------------------


def test_a_tracker_beyond_its_range_is_refused_before_planning(tmp_path, capsys):
    from testbed.__main__ import main as testbed_main
    from testbed.campaign.__main__ import main as campaign_main

    far = write(tmp_path / "far.toml", SMALL_CAMPAIGN + "[tracker]\nposition_mm = [1e7, 0, 0]\n")
    out = tmp_path / "campaign"
    assert campaign_main(["--config", str(far), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "[tracker] position_mm = [1e+07, 0, 0] puts the tracker 10000 m from the robot's base, " \
           "beyond a laser tracker's range (80 m)" in err
    assert not out.exists()
    measured = tmp_path / "m.csv"
    assert testbed_main(["measure", "--plan", str(EXAMPLE / "plan.csv"), "--config", str(far),
                         "--seed", "1", "--out", str(measured)]) == 2
    assert "beyond a laser tracker's range" in capsys.readouterr().err
    assert not measured.exists()
    spread = write(tmp_path / "spread.toml", SMALL_CAMPAIGN.replace('"geometric"', '"cell"')
                   + "[truth]\nregistration_std_mm = 1e7\n")
    assert campaign_main(["--config", str(spread), "--out", str(out)]) == 2
    assert "[truth] registration_std_mm = 1e+07 lets the truth put the tracker up to 173209 m " \
           "from the robot's base" in capsys.readouterr().err
    assert not out.exists()


# 5 ------------------------------------------------------------------------------------------------


def test_parameters_refuses_fewer_equations_than_parameters_and_a_capped_rank_is_never_clear(capsys):
    from testbed.cli.parameters import main
    from testbed.estimator.base_parameters import find_base_parameters

    assert main(["--poses", "10"]) == 2
    assert ("--poses 10 gives 30 equations (3 coordinates a pose) for the 45 parameters examined: "
            "the rank could not exceed 30") in capsys.readouterr().err
    assert main(["--poses", "15"]) == 0  # 45 equations: the rank shows above the 30 of 10 poses
    assert "rank 32 of 45" in capsys.readouterr().out
    stack = np.random.default_rng(0).standard_normal((4, 3, 20))  # 12 rows, 20 columns
    result = find_base_parameters(stack, [f"p{i}" for i in range(20)], ["mm"] * 20)
    assert result.rank == np.linalg.matrix_rank(stack.reshape(-1, 20)) == 12
    assert not result.clear_gap
    assert "the rank 12 is capped by the 12 equations (rows) for 20 columns" in result.gap_note


# 6 ------------------------------------------------------------------------------------------------


def test_quick_shrinks_the_trials_only_where_the_config_file_leaves_them(tmp_path, capsys):
    from testbed.campaign.__main__ import _parser, resolved_config
    from testbed.campaign.config import ValidationSection, config_toml, load_config
    from testbed.planning.planners import Hybrid

    def resolved(*argv: str):
        return resolved_config(_parser().parse_args(list(argv)))

    explicit = write(tmp_path / "explicit.toml", "[validation]\ntrials = 5000\n")
    config = resolved("--quick", "--config", str(explicit))
    assert config.validation.trials == 5000
    assert "--quick keeps [validation] trials = 5000" in capsys.readouterr().err
    assert load_config(write(tmp_path / "ran.toml", config_toml(config))).validation.trials == 5000
    assert config.plan.settings["runs"] == Hybrid().quick().runs < Hybrid().runs  # still shrunk
    left = write(tmp_path / "left.toml", "[validation]\nchunk_trials = 50\n")
    assert resolved("--quick", "--config", str(left)).validation.trials == 200
    assert resolved("--quick", "--config", str(explicit), "--trials", "300").validation.trials == 300
    assert resolved("--config", str(left)).validation.trials == ValidationSection.trials


# 7 ------------------------------------------------------------------------------------------------


def test_a_render_stage_that_drew_nothing_is_not_recorded_and_resume_renders(
        tmp_path, capsys, monkeypatch):
    from testbed.campaign.__main__ import main

    config = write(tmp_path / "c.toml", SMALL_CAMPAIGN)
    out = tmp_path / "campaign"
    monkeypatch.setattr("testbed.rendering.plan_snapshots.render_plan", lambda *a, **k: [])
    assert main(["--config", str(config), "--out", str(out)]) == 0
    assert "the render stage is not recorded as done" in capsys.readouterr().err
    stages = json.loads((out / "campaign.json").read_text())["stages"]
    assert "render" not in stages and "validate" in stages

    def render_one(experiments, folder, *args, **kwargs):  # OpenGL works again
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "pose_01.png").write_bytes(b"png")
        return [folder / "pose_01.png"]

    monkeypatch.setattr("testbed.rendering.plan_snapshots.render_plan", render_one)
    assert main(["--resume", "--out", str(out)]) == 0
    render = json.loads((out / "campaign.json").read_text())["stages"]["render"]
    assert render["rendered"] == 1 and list(render["outputs"]) == ["snapshots/pose_01.png"]


# 8 ------------------------------------------------------------------------------------------------


def test_a_dask_setting_without_distributed_is_refused_with_the_install_command(
        tmp_path, capsys, monkeypatch):
    from testbed.campaign.__main__ import main

    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed: ImportError
    config = write(tmp_path / "c.toml", SMALL_CAMPAIGN + 'dask = "tcp://127.0.0.1:8786"\n')
    assert main(["--config", str(config), "--out", str(tmp_path / "campaign")]) == 2
    err = capsys.readouterr().err
    assert "needs the 'distributed' package" in err
    assert 'pip install "calibration-testbed[dask]"' in err
    assert "internal error" not in err
    assert not (tmp_path / "campaign" / "plan.csv").exists()


# 9 ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("option", "value"), [("--width", "100000"), ("--height", "8193"),
                                               ("--width", "0")])
def test_render_refuses_an_image_size_beyond_the_offscreen_buffer_before_any_work(
        tmp_path, capsys, option, value):
    from testbed.cli.render import main
    from testbed.rendering.plan_snapshots import MAX_IMAGE_PX, check_image_size

    out = tmp_path / "snapshots"
    assert main(["--plan", str(EXAMPLE / "plan.csv"), "--out", str(out), option, value]) == 2
    assert f"{option} = {value} px is not an image size the offscreen buffer can render: give a " \
           f"whole number in [16, {MAX_IMAGE_PX}] px" in capsys.readouterr().err
    assert not out.exists()
    check_image_size(MAX_IMAGE_PX, 16)  # the bounds themselves are sizes


# 10 -----------------------------------------------------------------------------------------------


def test_a_dask_result_lost_with_the_only_worker_ends_the_map_with_a_worker_error(monkeypatch):
    """Deterministic fault injection of the race that hung a campaign: every task finished, then
    the only worker died before the results were fetched (they are lost and would be computed
    again, with no worker to do it). The thread's join is a safety net for a regression only."""
    distributed = pytest.importorskip("distributed")
    from testbed.executors.dask_cluster import DaskExecutor

    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                       dashboard_address=None)
    try:
        executor = DaskExecutor(cluster.scheduler_address, timeout_s=0.5)
        real_wait = DaskExecutor._wait

        def wait_then_lose_the_worker(self, pending):
            distributed.wait(list(pending))  # every task finished, its result on the worker
            cluster.scale(0)
            while not all(future.status == "lost" for future in pending):
                time.sleep(0.01)
            monkeypatch.setattr(DaskExecutor, "_wait", real_wait)
            return set(pending), set()  # reported done an instant before the loss

        monkeypatch.setattr(DaskExecutor, "_wait", wait_then_lose_the_worker)
        outcome: dict = {}

        def run() -> None:
            try:
                with executor:
                    outcome["result"] = executor.map(abs, [-1, -2, -3])
            except BaseException as exc:  # noqa: BLE001 - checked in the test's thread
                outcome["error"] = exc

        thread = threading.Thread(target=run, daemon=True)
        thread.start()
        thread.join(300)
        assert not thread.is_alive(), "the map still waits for results lost with their worker"
        assert isinstance(outcome.get("error"), WorkerError), outcome
        assert "has had no worker for 0.5 s with 3 of 3 tasks unfinished" in str(outcome["error"])
    finally:
        cluster.close()


# 11 -----------------------------------------------------------------------------------------------


def test_resume_after_the_default_robot_file_changed_is_refused_naming_it(
        tmp_path, capsys, monkeypatch):
    from testbed.campaign.__main__ import main
    from testbed.campaign.config import load_config
    from testbed.campaign.folder import check_folder
    from testbed.campaign.run import Campaign
    from testbed.robot import robot_model

    kr270 = Path(shutil.copy(robot_model.KR270_MJCF, tmp_path / "kr270.xml"))
    monkeypatch.setattr(robot_model, "KR270_MJCF", kr270)  # the default robot, a copy to edit
    config = write(tmp_path / "c.toml", SMALL_CAMPAIGN.replace("workers = 1", "workers = 1\n"
                                                                "render = false\nexport = false"))
    out = tmp_path / "campaign"

    def stop_after_one(done: int) -> None:
        raise Stop

    with pytest.raises(Stop):
        Campaign(load_config(config), check_folder(out, resume=False)).run(on_chunk=stop_after_one)
    record = json.loads((out / "campaign.json").read_text())
    assert 'model = ""' in (out / "config.toml").read_text()  # the default robot, by no path
    import hashlib

    assert record["model_sha256"] == hashlib.sha256(kr270.read_bytes()).hexdigest()
    kr270.write_text(kr270.read_text().replace("</mujoco>", "<!-- edited -->\n</mujoco>"))
    assert main(["--resume", "--out", str(out)]) == 2
    assert (f"the robot's model file {kr270} changed after the run started"
            in capsys.readouterr().err)
    assert len(list((out / "mc_chunks").glob("*.csv"))) == 1  # no chunk ran on the edited robot
