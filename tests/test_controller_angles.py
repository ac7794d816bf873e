"""Controller angles in, model angles inside: the model file's coupling q_model = C q_controller + o.

The FANUC R-2000iC/165F's controller shows J3 from the horizontal, its model θ3 = J3 + J2
(ROS-Industrial's ``J23_factor = 1``, assets/fanuc_r2000ic_165f/README.md): its plans and
measurements carry J3, and identifying them gives what the same poses in model angles give on a copy
of the file without the statement. The three other arms state nothing and read and write exactly
as the model's angles.
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from robot_files import ASSET_ARMS, TEST_ARM_XML

from testbed.cli import identify, measure
from testbed.errors import InputError, ModelFileError
from testbed.estimator.serial_chain import SerialChain
from testbed.planning.feasibility import Feasibility
from testbed.planning.objective import Objective
from testbed.planning.problem import PlanningProblem
from testbed.pose_set import PoseSet
from testbed.resolution import resolve
from testbed.robot.robot_model import load_robot
from testbed.scenario import Constraints, get_scenario

FANUC_MJCF = ASSET_ARMS["fanuc"]
FANUC = load_robot(FANUC_MJCF)
STATEMENTS = ("testbed:controller_coupling", "testbed:controller_offset_deg",
              "testbed:controller_range_deg")
J3_RANGE_DEG = (-132.0, 180.0)  # the operator's manual's J3, the controller's (README)


@pytest.fixture
def rng():
    return np.random.default_rng(20261218)


def _without_statements(text: str) -> str:
    """The model file's text with the controller statements (and their comments) removed."""
    text = re.sub(r"\s*<!--(?:(?!-->).)*?(?:controller's angles|controller's J3 range).*?-->", "",
                  text, flags=re.S)
    return re.sub(r"\s*<numeric name=\"testbed:controller_[^>]*/>", "", text)


def _fanuc_copy(tmp_path: Path, data: dict[str, str] | None = None, name="r2000.xml") -> Path:
    """A copy of the FANUC's file: without the controller statements, or with some given data."""
    text = FANUC_MJCF.read_text(encoding="utf-8")
    if data is None:
        text = _without_statements(text)
        assert "testbed:controller" not in text
    for statement, values in (data or {}).items():
        text, count = re.subn(rf"(<numeric name=\"{statement}\" data=\")[^\"]*",
                              rf"\g<1>{values}", text)
        assert count == 1
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _coupled_test_arm(tmp_path: Path) -> Path:
    """The test arm (a hinge, a slide, two hinges) with a dense coupling, offsets and a range."""
    coupling = "1 0 0.2 0  3 1 0 0  0.5 0 1 0.1  0 -2 0.3 1"  # row 2: the slide, [mm] per [deg]
    statements = (f'<custom><numeric name="testbed:controller_coupling" data="{coupling}"/>'
                  '<numeric name="testbed:controller_offset_deg" data="5 12 -3 90"/></custom>')
    path = tmp_path / "coupled_arm.xml"
    path.write_text(TEST_ARM_XML.replace("</mujoco>", statements + "</mujoco>"), encoding="utf-8")
    return path


def _controller_by_hand(q_model_rad: np.ndarray) -> np.ndarray:
    """The FANUC controller's angles in [deg], from README's relation, not from the testbed."""
    q = np.rad2deg(q_model_rad)
    q[:, 2] = q[:, 2] - q[:, 1]  # J3 = θ3 − θ2
    return q


def test_the_fanuc_file_states_theta3_is_j3_plus_j2_and_the_manuals_j3_range():
    controller = FANUC.controller
    q_controller = np.deg2rad([[10.0, 20.0, -30.0, 40.0, 50.0, 60.0]])
    np.testing.assert_allclose(controller.to_model(q_controller),
                               np.deg2rad([[10.0, 20.0, -10.0, 40.0, 50.0, 60.0]]), rtol=0,
                               atol=1e-15)
    np.testing.assert_array_equal(np.rad2deg([controller.lower[2], controller.upper[2]]),
                                  J3_RANGE_DEG)
    assert np.all(np.isinf(np.delete(controller.lower, 2)))


@pytest.mark.parametrize("make", [lambda tmp: FANUC_MJCF, _coupled_test_arm], ids=["fanuc", "dense"])
def test_controller_to_model_to_controller_round_trips_to_1e_12(make, tmp_path, rng):
    robot = load_robot(make(tmp_path))
    q_controller = rng.uniform(-3.0, 3.0, size=(500, robot.n_joints)) * np.where(
        robot.prismatic, 0.1, 1.0)
    back = robot.to_controller(robot.from_controller(q_controller))
    np.testing.assert_allclose(back, q_controller, rtol=0, atol=1e-12)
    q_model = robot.random_configurations(rng, 500)
    np.testing.assert_allclose(robot.from_controller(robot.to_controller(q_model)), q_model,
                               rtol=0, atol=1e-12)


def test_a_coupling_stated_in_deg_and_mm_maps_the_table_values_as_written(tmp_path):
    """Row 2 of the dense coupling gives the slide's mm from the pan's deg: q2 = 3 q1 + q2c + 12."""
    robot = load_robot(_coupled_test_arm(tmp_path))
    controller_table = np.array([[10.0, 50.0, -20.0, 30.0]])  # deg, mm, deg, deg as written
    coupling = np.array([[1, 0, 0.2, 0], [3, 1, 0, 0], [0.5, 0, 1, 0.1], [0, -2, 0.3, 1]])
    expected = controller_table @ coupling.T + [5, 12, -3, 90]
    model = robot.from_controller(robot.from_table_units(controller_table))
    np.testing.assert_allclose(robot.to_table_units(model), expected, rtol=1e-14, atol=1e-12)


def test_a_fanuc_plan_in_controller_angles_identifies_as_the_same_poses_in_model_angles(
        tmp_path, rng):
    """Measured and identified from J3, the numbers of the model-angle run on the uncoupled file."""
    q_model = FANUC.random_configurations(rng, 16)
    uncoupled = _fanuc_copy(tmp_path)
    assert load_robot(uncoupled).controller is None
    columns = list(FANUC.joint_columns)
    runs = {}
    for name, robot, angles_deg in (("controller", FANUC_MJCF, _controller_by_hand(q_model)),
                                    ("model", uncoupled, np.rad2deg(q_model))):
        plan, measured, identified = (tmp_path / f"{name}-{f}.csv"
                                      for f in ("plan", "measurements", "identified"))
        pd.DataFrame(angles_deg, columns=columns).to_csv(plan, index=False)
        common = ["--robot", str(robot), "--scenario", "geometric"]
        assert measure.main(["--plan", str(plan), "--seed", "5", "--out", str(measured),
                             *common]) == 0
        assert identify.main(["--measurements", str(measured), "--out", str(identified),
                              *common]) == 0
        fit = pd.read_csv(identified, keep_default_na=False)
        runs[name] = (pd.read_csv(measured), fit[fit["kind"] == "parameter"])
    (coupled_rows, coupled_fit), (model_rows, model_fit) = runs["controller"], runs["model"]
    # the measurement file carries the controller's angles it was given, the positions agree
    np.testing.assert_allclose(coupled_rows[columns].to_numpy(), _controller_by_hand(q_model),
                               rtol=0, atol=1e-9)
    positions = ["x_mm", "y_mm", "z_mm"]
    np.testing.assert_allclose(coupled_rows[positions].to_numpy(), model_rows[positions].to_numpy(),
                               rtol=0, atol=1e-9)
    assert len(coupled_fit) > 20 and list(coupled_fit["name"]) == list(model_fit["name"])
    for column in ("value", "std"):
        np.testing.assert_allclose(coupled_fit[column].to_numpy(float),
                                   model_fit[column].to_numpy(float), rtol=1e-9, atol=1e-10)


@pytest.mark.parametrize("data, said", [
    ("1 0 0 0 0 0  0 1 0 0 0 0  0 1 0 0 0 0  0 0 0 1 0 0  0 0 0 0 1 0  0 0 0 0 0 1", "singular"),
    ("1 0 0 0 0 0  0 1 0 0 0 0  0 1 1 0 0 0  0 0 0 1 0 0  0 0 0 0 1 0", "6x6 = 36"),
])
def test_a_coupling_that_cannot_be_inverted_is_refused_naming_the_file_and_the_fix(
        data, said, tmp_path):
    path = _fanuc_copy(tmp_path, {"testbed:controller_coupling": data}, name="bad_coupling.xml")
    with pytest.raises(ModelFileError) as error:
        load_robot(path)
    message = str(error.value)
    assert str(path) in message and "testbed:controller_coupling" in message and said in message
    assert "row" in message  # how to write C: one row per model joint


def test_a_controller_range_with_a_lower_end_above_its_upper_is_refused(tmp_path):
    bounds = "-inf inf  -inf inf  180 -132  -inf inf  -inf inf  -inf inf"
    path = _fanuc_copy(tmp_path, {"testbed:controller_range_deg": bounds}, name="bad_range.xml")
    with pytest.raises(ModelFileError, match="lower below upper"):
        load_robot(path)


def test_a_plan_row_outside_the_controllers_j3_range_is_refused_in_controller_terms(tmp_path):
    """J2 = 60°, J3 = −135°: θ3 = −75° lies in the model's box (−79 … 180°), J3 not in −132 … 180°."""
    plan = tmp_path / "plan.csv"
    plan.write_text(",".join(FANUC.joint_columns) + "\n0,20,-30,0,-60,0\n0,60,-135,0,0,0\n")
    with pytest.raises(InputError) as error:
        PoseSet.read_csv(plan, FANUC)
    message = str(error.value)
    assert "row 2" in message and "joint_3 reads -135.0000 deg on the controller (q3_deg)" in message
    assert "[-132, 180] deg by 3.0000 deg" in message


def test_a_test_pose_outside_the_controllers_j3_range_is_refused_when_resolved():
    scenario = replace(get_scenario("geometric"), test_pose_deg=(0.0, 60.0, -75.0, 0.0, 0.0, 0.0))
    with pytest.raises(InputError, match=r"test_pose_deg = \[0, 60, -75, 0, 0, 0\] \(model angles\): "
                       r"joint joint_3 reads -135.0000 deg on the controller"):
        resolve(scenario, FANUC)


def test_sampling_and_the_checks_keep_the_controllers_j3_range(rng):
    feasibility = Feasibility(FANUC, SerialChain.from_robot(FANUC),
                              Constraints(min_smr_height_mm=-1e6, min_smr_radius_mm=0.0))
    q = feasibility.sample_configurations(rng, 3000)
    j3 = _controller_by_hand(q)[:, 2]
    assert np.all((j3 >= J3_RANGE_DEG[0]) & (j3 <= J3_RANGE_DEG[1]))
    # the range binds at the top, the sampler still covers it; at the bottom the floor binds
    # first (no pose of 200,000 random ones below J3 = -118° keeps the wrist off it), few poses
    # come near that, and the sampler reaches them
    assert j3.min() < -100 and j3.max() > 170
    outside = np.deg2rad([[0, 60, -75, 0, 0, 0], [0, -50, 135, 0, 0, 0]])  # J3 -135 and 185
    inside = np.deg2rad([[0, 60, -70, 0, 0, 0], [0, -40, 135, 0, 0, 0]])  # J3 -130 and 175
    box = np.all((outside >= FANUC.lower_rad) & (outside <= FANUC.upper_rad))
    assert box  # only the controller's range refuses these
    limits = feasibility.robot.controller.limit_values(np.vstack([outside, inside]))
    np.testing.assert_array_equal(np.any(limits > 0, axis=1), [True, True, False, False])
    np.testing.assert_array_equal(feasibility.is_feasible(np.vstack([outside[1:], inside[1:]])),
                                  [False, True])  # J3 -130 puts the wrist through the floor
    values = feasibility.constraint_values(outside)
    assert np.max(values, axis=-1) == pytest.approx(np.deg2rad([3.0, 5.0]), abs=1e-12)


def test_the_gradient_planners_penalty_sees_the_controllers_range_with_its_exact_gradient(
        tmp_path, rng):
    """The penalty's gradient against central differences, and its controller term (the coupled
    file's penalty less the uncoupled copy's) against its closed form at J3 = -135°."""
    objectives = [Objective(PlanningProblem(resolve("geometric", load_robot(path)), 9))
                  for path in (FANUC_MJCF, _fanuc_copy(tmp_path))]
    q = objectives[0].problem.sample_experiments(rng, 18)[0].reshape(2, 9, 6)
    q[0, 1] = np.deg2rad([0, 60, -75, 0, 0, 0])  # J3 = -135°: plan 0 leaves the range

    def penalty(plans, objective=objectives[0]):  # f(weight 1) - f(weight 0): the penalty alone
        one, zero = (objective.search_terms(plans, np.zeros(plans.shape[:2]), w) for w in (1, 0))
        return one[0] - zero[0], one[1] - zero[1], one[4]

    value, gradient, feasible = penalty(q)
    assert list(feasible) == [False, True]
    step = 1e-7
    for k in range(6):  # central differences at the pose outside the range
        shifted = np.repeat(q[:1], 2, axis=0)
        shifted[0, 1, k] += step
        shifted[1, 1, k] -= step
        f = penalty(shifted)[0]
        assert gradient[0, 1, k] == pytest.approx((f[0] - f[1]) / (2 * step), rel=1e-6, abs=1e-6)
    uncoupled_value, uncoupled_gradient, _ = penalty(q, objectives[1])
    scale, margin = 0.1, 0.01  # CONTROLLER_LIMIT_SCALE_RAD, PENALTY_MARGIN
    active = np.deg2rad(3.0) / scale + margin  # g = lower - J3 = 3°
    assert value[0] - uncoupled_value[0] == pytest.approx(active**2, rel=1e-9)
    expected = 2 * active / scale * np.array([0, 1, -1, 0, 0, 0])  # d(-J3)/dq = (0, 1, -1, …)
    np.testing.assert_allclose(gradient[0, 1] - uncoupled_gradient[0, 1], expected, rtol=1e-9,
                               atol=1e-9)


@pytest.mark.parametrize("arm", ["kr270", "ur5e", "iiwa14"])
def test_the_robots_that_state_no_coupling_read_and_write_the_models_angles_exactly(arm):
    robot = load_robot(ASSET_ARMS[arm])
    assert robot.controller is None
    assert not any(s in ASSET_ARMS[arm].read_text(encoding="utf-8") for s in STATEMENTS)
    q = robot.random_configurations(np.random.default_rng(7), 50)
    box = np.random.default_rng(7).uniform(robot.lower_rad, robot.upper_rad, (50, robot.n_joints))
    np.testing.assert_array_equal(q, box)  # the draws of the joints' box, untouched
    table = PoseSet.unloaded(q).to_frame(robot)
    np.testing.assert_array_equal(table[list(robot.joint_columns)].to_numpy(),
                                  robot.to_table_units(q))
    np.testing.assert_array_equal(PoseSet.from_frame(table, robot).q_rad,
                                  robot.from_table_units(robot.to_table_units(q)))
