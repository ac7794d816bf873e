"""The robot's own collision model in every scenario, and plans of poses a controller takes.

Every planner's plan on every shipped robot, in the geometric scenario (no cell), keeps its links
that are not adjacent and the floor at least the 20 mm clearance apart, measured independently
(``robot_collision_reference``: MuJoCo's pairwise distances on the asset folder's own scene); its
angles, read back from the plan file, are multiples of the controller's resolution; and it holds
each pose once (k times with repetition).
"""

from __future__ import annotations

import numpy as np
import pytest
from robot_collision_reference import ReferenceDistances
from robot_files import ASSET_ARMS

from testbed.campaign.planner_settings import build_planner
from testbed.cell.robot_collisions import DEFAULT_CLEARANCE_MM, RobotCollisions
from testbed.cli.check import main as check_command
from testbed.errors import ModelFileError
from testbed.planning.planners import PLANNERS
from testbed.planning.planners.multistart_gradient import _keep_distinct
from testbed.planning.problem import PlanningProblem
from testbed.planning.repeated_poses import distinct_plans, repeated_poses
from testbed.pose_set import PoseSet
from testbed.resolution import resolve
from testbed.robot.robot_model import load_robot
from testbed.scenario import get_scenario

SHORT = {"iterations": 10}
EVOLUTION = {"population": 10, "generations": 3}
# (planner, its [plan.settings] table at a small budget, repeat)
SETTINGS = {
    "random": ("random", {"plans": 20, "plans_per_task": 20}, 1),
    "gradient": ("gradient", {"starts": 2, "starts_per_task": 2, "descent": SHORT}, 1),
    "genetic": ("genetic", {"runs": 1, "evolution": EVOLUTION}, 1),
    "hybrid": ("hybrid", {"runs": 2, "evolution": EVOLUTION, "descent": SHORT}, 1),
    "exchange": ("exchange", {"starts": 1, "pool": 60, "sweeps": 1, "starts_per_task": 1}, 1),
    "repetition": ("random", {"plans": 20, "plans_per_task": 20}, 2),
}
STEP_TOLERANCE = 1e-6  # of a step: a plan file's angle this near a multiple of it is on it


@pytest.fixture(scope="module", params=sorted(ASSET_ARMS))
def arm(request):
    robot = load_robot(ASSET_ARMS[request.param])
    scenario = resolve(get_scenario("geometric"), robot)
    m = -(-len(scenario.parameters) // 3) + 1  # a pose more than the parameters need
    return scenario, m, ReferenceDistances(robot.mjcf_path.parent / "scene.xml")


def test_every_registered_planner_is_tried_here():
    assert set(SETTINGS) == set(PLANNERS)


@pytest.mark.parametrize("name", sorted(SETTINGS))
def test_every_planners_plan_keeps_the_clearance_the_steps_and_each_pose_once(arm, name, tmp_path):
    scenario, m, reference = arm
    planner_name, settings, repeat = SETTINGS[name]
    problem = PlanningProblem(scenario, m * repeat)
    plan = build_planner(planner_name, settings, repeat).plan(problem, seed=3)
    csv_path, _ = plan.write(tmp_path / "plan.csv")
    robot = scenario.robot
    written = PoseSet.read_csv(csv_path, robot)
    np.testing.assert_allclose(written.q_rad, plan.experiments.q_rad, rtol=0, atol=1e-12)
    least_mm = reference.least_mm(written.q_rad)
    assert least_mm.min() >= DEFAULT_CLEARANCE_MM - 1e-3, least_mm
    steps = plan.experiments.to_frame(robot)[list(robot.joint_columns)].to_numpy() / \
        robot.controller_resolution_deg
    assert np.abs(steps - np.rint(steps)).max() < STEP_TOLERANCE
    text = csv_path.read_text().splitlines()[1]
    assert all(len(value.partition(".")[2]) <= 3 for value in text.split(",")[: robot.n_joints])
    distinct = written.q_rad[::repeat]
    assert distinct_plans(robot.round_to_controller(distinct))
    np.testing.assert_array_equal(written.q_rad, np.repeat(distinct, repeat, axis=0))


def test_the_check_measures_the_least_pairwise_distance_of_the_links_and_the_floor(arm, rng):
    scenario, _, reference = arm
    robot = scenario.robot
    q = robot.random_configurations(rng, 300)
    check = RobotCollisions.cached(robot).check(q)
    expected = reference.least_mm(q) - DEFAULT_CLEARANCE_MM
    near = expected < 40.0  # within the report range, 50 mm beyond the clearance
    assert near.sum() > 50 and (expected < 0).sum() > 10
    np.testing.assert_allclose(check.margin_mm[near], expected[near], atol=1e-3)
    np.testing.assert_array_equal(check.collision_free, expected >= 0)
    np.testing.assert_array_equal(RobotCollisions.cached(robot).collision_free(q), expected >= 0)


def test_each_pair_a_file_excludes_stays_within_the_clearance_and_never_touches(rng):
    """The UR5e's excluded pairs: no pose separates them by the clearance (so none could keep it),
    and their visual shapes never touch (so no collision is hidden)."""
    robot = load_robot(ASSET_ARMS["ur5e"])
    reference = ReferenceDistances(robot.mjcf_path.parent / "scene.xml")
    q = robot.random_configurations(rng, 1000)
    pairs = [("base", "upper_arm_link"), ("forearm_link", "wrist_2_link"),
             ("wrist_1_link", "wrist_3_link")]
    for first, second in pairs:
        collision = reference.least_mm(q, reference.body_pair(first, second, 3))
        visual = reference.least_mm(q, reference.body_pair(first, second, 2))
        assert collision.max() < DEFAULT_CLEARANCE_MM, (first, second)
        assert visual.min() > 5.0, (first, second)


def test_the_fanucs_upper_arm_meets_the_forearm_only_where_its_shapes_do(rng):
    robot = load_robot(ASSET_ARMS["fanuc"])
    reference = ReferenceDistances(robot.mjcf_path.parent / "scene.xml")
    q = robot.random_configurations(rng, 1000)
    collision = reference.least_mm(q, reference.body_pair("link_2", "link_4", 3))
    visual = reference.least_mm(q, reference.body_pair("link_2", "link_4", 2))
    folded = q[:, 2] < np.deg2rad(-54.0)  # the forearm down along the upper arm's beam
    assert (collision[folded] < 0).any() and np.all(collision[~folded] > 0)
    # unfolded, the hub's capsule keeps the forearm tube 67.4 mm off, as the hub does; the tube's
    # square box comes 14 mm nearer with J4 turned
    unfolded = q[:, 2] > np.deg2rad(-45.0)
    np.testing.assert_allclose(visual[unfolded].min(), 67.4, atol=0.1)
    np.testing.assert_allclose(collision[unfolded].min(), 53.4, atol=0.1)


@pytest.mark.parametrize("name", ["kr270", "fanuc"])
def test_rounding_takes_the_nearest_controller_step_inside_the_limits(name, rng):
    robot = load_robot(ASSET_ARMS[name])
    q = robot.random_configurations(rng, 2000)
    q[:5], q[5:10] = robot.lower_rad, robot.upper_rad
    rounded = robot.round_to_controller(q)
    steps = robot.to_table_units(robot.to_controller(rounded)) / robot.controller_resolution_deg
    assert np.abs(steps - np.rint(steps)).max() < STEP_TOLERANCE
    moved = np.abs(robot.to_table_units(robot.to_controller(rounded) - robot.to_controller(q)))
    assert moved[10:].max() <= 0.0005 + 1e-9  # the nearest step, away from the limits
    assert moved.max() <= 0.001 + 1e-9  # the step inside, at a limit
    assert np.all(rounded >= robot.lower_rad) and np.all(rounded <= robot.upper_rad)
    assert robot.within_controller_range(rounded).all()
    np.testing.assert_array_equal(robot.round_to_controller(rounded), rounded)


def _kr270_stating(tmp_path, numeric: str):
    text = ASSET_ARMS["kr270"].read_text()
    path = tmp_path / "kr270.xml"
    path.write_text(text.replace("  <custom>\n", f"  <custom>\n    {numeric}\n", 1))
    return path


def test_the_model_file_states_the_controllers_resolution(tmp_path):
    robot = load_robot(_kr270_stating(
        tmp_path, '<numeric name="testbed:controller_resolution_deg" data="0.01"/>'))
    np.testing.assert_array_equal(robot.controller_resolution_deg, np.full(6, 0.01))
    scenario = resolve(get_scenario("geometric"), robot)
    plan = build_planner(*SETTINGS["random"]).plan(PlanningProblem(scenario, 4), seed=1)
    steps = plan.experiments.to_frame(robot)[list(robot.joint_columns)].to_numpy() / 0.01
    assert np.abs(steps - np.rint(steps)).max() < STEP_TOLERANCE
    assert np.abs(steps / 10 - np.rint(steps / 10)).max() > 0.05  # not on the default's grid
    for k, data in enumerate(("0.01 0.01", "0 0.01 0.01 0.01 0.01 0.01")):
        (tmp_path / str(k)).mkdir()
        bad = _kr270_stating(tmp_path / str(k),
                             f'<numeric name="testbed:controller_resolution_deg" data="{data}"/>')
        with pytest.raises(ModelFileError, match="controller_resolution_deg .* one positive"):
            load_robot(bad)


def test_the_gradient_keeps_two_poses_that_round_alike_apart():
    best = np.array([[[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]]])
    q = np.array([[[0.1, 0.2], [0.1 + 1e-7, 0.2], [0.5, 0.6]]])  # pose 2 met pose 1
    q_kept, commanded, distinct = _keep_distinct(q, np.round(q, 4), best, lambda x: np.round(x, 4))
    np.testing.assert_array_equal(q_kept[0, 1], best[0, 1])
    np.testing.assert_array_equal(q_kept[0, [0, 2]], q[0, [0, 2]])
    assert distinct.all() and not repeated_poses(commanded).any()


def test_the_check_command_reports_the_collision_model_in_a_scenario_without_a_cell(tmp_path,
                                                                                  capsys):
    path = tmp_path / "plan.csv"
    path.write_text("q1_deg,q2_deg,q3_deg,q4_deg,q5_deg,q6_deg\n0,-90,90,0,0,0\n0,-90,90,0,0,0\n"
                    "0,-10,100,0,90,0\n0,-30,-110,0,-120,0\n29.7001,-60,60,0,-60,0\n")
    assert check_command(["--plan", str(path), "--scenario", "geometric"]) == 1
    out = capsys.readouterr().out
    assert "5 poses of kr270.xml in 'geometric' (no work cell" in out
    assert "\npose 3: collision: the floor and link_5 collision geom 1 overlap by" in out
    assert "\npose 4: collision: link_4 collision geom 1 and link_6 collision geom 1 are" in out
    assert "3 of 5 poses keep the robot's collision clearance; 2 do not\n" in out
    assert "rows 5) are not multiples of the controller's resolution (0.001 deg)" in out
    assert "rows 2 repeat an earlier pose" in out
