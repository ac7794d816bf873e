"""The `cell` scenario on every shipped robot: its cell placed on the robot, its refusals explained,
its prediction held.

References: the robot folders' cell.toml read with tomllib, the KR 270's cell of docs/cell.md
times the ratio of the reaches (``RobotModel.reach_mm``), and per robot a committed campaign
(results/example-cell-<robot>/, 1,000 Monte-Carlo trials) whose interval must hold the ρ0 the code
predicts for its plan, and a noise-free fit to its simulated truth that must leave the test pose
far inside ρ0 (an error the model cannot describe adds to the noise's: what made the iiwa's
prediction fail, 0.026 mm against 0.0168).
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest
from robot_files import ASSET_ARMS

from testbed.errors import InputError, PlanningError
from testbed.estimator.gauss_newton import levenberg_marquardt
from testbed.estimator.weighting import whitening_at
from testbed.planning.feasibility import Feasibility
from testbed.pose_set import PoseSet
from testbed.resolution import resolve
from testbed.robot.robot_model import KR270_MJCF, load_robot
from testbed.scenario import get_scenario
from testbed.scenario.cell_spec import DEFAULT_CELL
from testbed.scenario.robot_cell import cell_file, stated_cell
from testbed.scenario.tracker import TrackerSpec
from testbed.truth.laser_tracker import LaserTracker
from testbed.truth.simulated_robot import SimulatedRobot
from testbed.truth.true_robot import TrueRobot
from testbed.validation.monte_carlo import MonteCarloValidation

RESULTS = Path(__file__).resolve().parents[1] / "results"
EXAMPLES = {"ur5e": "example-cell-ur5e", "iiwa14": "example-cell-iiwa14",
            "fanuc": "example-cell-fanuc"}


def test_the_kr270_cell_and_tracker_are_the_named_ones_bit_for_bit(robot):
    resolved = resolve("cell", robot)
    assert resolved.cell == DEFAULT_CELL and resolved.tracker == get_scenario("cell").tracker
    assert not cell_file(robot).exists()


@pytest.mark.parametrize("name", ["ur5e", "iiwa14"])
def test_a_robot_folders_cell_file_places_the_tracker_and_the_obstacles(name):
    path = ASSET_ARMS[name]
    stated = tomllib.loads(path.with_suffix(".cell.toml").read_text())
    resolved = resolve("cell", load_robot(path))
    assert resolved.tracker.position_mm == tuple(stated["tracker"]["position_mm"])
    boxes = {b["name"]: b for b in stated["cell"]["boxes"]}
    assert {b.name: (b.centre_mm, b.half_size_mm) for b in resolved.cell.boxes} == {
        n: (tuple(b["centre_mm"]), tuple(b["half_size_mm"])) for n, b in boxes.items()}
    # what the file leaves out is the scenario's: the tracker's sizes and the clearances
    assert resolved.cell.tripod_radius_mm == DEFAULT_CELL.tripod_radius_mm
    assert resolved.cell.clearance_mm == DEFAULT_CELL.clearance_mm
    assert resolved.tracker.noise == "range" and resolved.tracker.acceptance_half_angle_deg == 30.0


def test_a_robot_without_a_cell_file_gets_the_kr270_cell_scaled_by_reach():
    fanuc = load_robot(ASSET_ARMS["fanuc"])
    ratio = fanuc.reach_mm / load_robot(KR270_MJCF).reach_mm
    resolved = resolve("cell", fanuc)
    assert np.allclose(resolved.tracker.position_mm, np.array([3500.0, -2000.0, 1500.0]) * ratio,
                       rtol=1e-15)
    table = resolved.cell.boxes[0]
    assert np.allclose(table.centre_mm, np.array([2000.0, 1300.0, 400.0]) * ratio, rtol=1e-15)
    assert np.allclose(table.half_size_mm, np.array([600.0, 400.0, 400.0]) * ratio, rtol=1e-15)
    assert resolved.cell.tracker_head_radius_mm == 150.0  # the tracker's size, not the robot's


def test_what_the_user_sets_is_used_as_given_and_the_rest_is_the_robots():
    ur5e = load_robot(ASSET_ARMS["ur5e"])
    named = get_scenario("cell")
    mine = dataclasses.replace(named, tracker=dataclasses.replace(
        named.tracker, position_mm=(2000.0, 0.0, 1000.0)), cell=dataclasses.replace(
        named.cell, clearance_mm=35.0))
    resolved = resolve(mine, ur5e)
    assert resolved.tracker.position_mm == (2000.0, 0.0, 1000.0)
    assert resolved.cell.clearance_mm == 35.0
    assert resolved.cell.boxes == stated_cell(ur5e).cell["boxes"]
    assert resolve(resolved.as_scenario(), ur5e).cell == resolved.cell  # as config.toml records it


@pytest.mark.parametrize("text, problem", [
    ("[tracker]\nnoise = 'isotropic'\n", "is not the tracker's placement"),
    ("[cell]\nclearance_mm = -1\n", "clearance_mm"),
    ("[robot]\nmodel = 'x'\n", "unknown section [robot]"),
])
def test_a_bad_cell_file_is_refused_naming_the_file_and_the_key(tmp_path, text, problem):
    source = ASSET_ARMS["ur5e"]
    shutil.copy(source, tmp_path / source.name)
    (tmp_path / "cell.toml").write_text("[scenario]\nname = 'cell'\n")  # a campaign's: not read
    (tmp_path / source.with_suffix(".cell.toml").name).write_text(text)
    with pytest.raises(InputError, match=r"ur5e\.cell\.toml") as refused:
        resolve("cell", load_robot(tmp_path / source.name))
    assert problem in str(refused.value)


def test_a_cell_that_admits_no_pose_names_the_constraint_its_margin_and_the_fix():
    ur5e = load_robot(ASSET_ARMS["ur5e"])
    named = get_scenario("cell")
    behind_the_fence = dataclasses.replace(named, tracker=TrackerSpec(
        frame="tracker", noise="range", position_mm=(-1500.0, 0.0, 1000.0)))
    resolved = resolve(behind_the_fence, ur5e)
    from testbed.estimator.serial_chain import SerialChain

    feasibility = Feasibility(ur5e, SerialChain.from_robot(ur5e), resolved.constraints,
                              resolved.loads_required, resolved.cell, resolved.tracker)
    with pytest.raises(PlanningError) as refused:
        feasibility.sample_configurations(np.random.default_rng(0), 64, max_draws=4096)
    message = str(refused.value)
    assert "only 0 of 64 feasible configurations in 4096 random draws" in message
    assert "C6 line of sight rules out the most" in message and "safety fence" in message
    assert "[tracker] position_mm" in message  # the fix
    failing, checked = map(int, message.split("C6 line of sight fails on ")[1].split(",")[0]
                           .split(" of "))
    assert failing > 0.9 * checked  # the fence blocks (almost) every beam that C1-C4 leave


def _example(name: str) -> Path:
    return RESULTS / EXAMPLES[name]


@pytest.mark.parametrize("name", list(EXAMPLES))
def test_the_cell_campaign_of_every_robot_predicts_inside_its_monte_carlo_interval(name):
    """The committed campaign's interval (1,000 trials) holds the ρ0 this code predicts for its
    plan, and a noise-free fit to its truth leaves the test pose within a tenth of ρ0."""
    folder = _example(name)
    summary = json.loads((folder / "summary.json").read_text())
    config = tomllib.loads((folder / "config.toml").read_text())
    robot = load_robot(ASSET_ARMS[name])
    assert Path(summary["robot"]).name == ASSET_ARMS[name].name and summary["trials"] == 1000
    scenario = resolve(get_scenario("cell"), robot)
    assert scenario.tracker.position_mm == tuple(config["tracker"]["position_mm"])
    plan = PoseSet.read_csv(folder / "plan.csv", robot, allow_extra=True)
    truth = TrueRobot.read_json(folder / "truth.json", robot)
    tracker = LaserTracker.for_scenario(scenario, truth.tracker)
    validation = MonteCarloValidation.prepare(
        plan, scenario, SimulatedRobot.with_cell_loads(truth, robot), tracker, 0)
    low, high = summary["rho0_ci95_mm"]
    assert low <= validation.predicted_rho0_mm <= high
    assert validation.predicted_rho0_mm == pytest.approx(summary["rho0_predicted_mm"], rel=1e-6)
    measured = tracker.in_own_frame(validation.truth_plan_mm)[None]
    weights = whitening_at(tracker.noise, validation.model.frame.beam_mm(measured))
    fit = levenberg_marquardt(validation.model, validation.experiments, measured,
                              validation.xtol, weights=weights)
    test = validation.model.predict_mm(fit.estimate[:, None, :], validation.test.q_rad,
                                       validation.test.wrench)[0, 0]
    assert np.linalg.norm(test - validation.truth_test_mm) < 0.1 * validation.predicted_rho0_mm
