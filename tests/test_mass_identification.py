"""Calibration robust to the masses: the weight's sag identified (``k_mass``), not assumed.

The truth (MuJoCo) carries the links and the 5 kg tool 1.1 times as heavy as the model file states;
the model weighs the nominal masses. References: the truth's own compliances and mass scale (each
``k_mass`` must come out as k (s - 1)), and the truth's SMR at the test pose under the test force.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest
from kr270 import on_kr270

from testbed.calibrated_model.calibrated_robot import calibrated_robot
from testbed.cli import compensate, predict
from testbed.errors import InputError
from testbed.estimator.arm_weight import ArmWeight
from testbed.estimator.estimator_model import EstimatorModel
from testbed.estimator.identification import identify
from testbed.estimator.identified_model import IdentifiedModel
from testbed.estimator.identified_model_file import read_identified_model, write_identified_model
from testbed.estimator.minimal_set import minimal_of, random_experiments
from testbed.planning.objective import Objective
from testbed.planning.problem import LOAD_DIRECTION, PlanningProblem
from testbed.pose_set import POSITION_COLUMNS, PoseSet
from testbed.robot.parameters import Deviation
from testbed.robot.wrench import Wrench
from testbed.scenario import get_scenario
from testbed.scenario.model_spec import ModelSpec
from testbed.scenario.truth_spec import TruthSpec
from testbed.truth.laser_tracker import LaserTracker
from testbed.truth.simulated_robot import SimulatedRobot
from testbed.truth.true_robot import TrueRobot

MASS_SCALE = 1.1
POSES = 15  # 45 rows for the 19 parameters of paper9+elastostatic5+mass
K_RTOL = 1e-6  # noise-free: the compliances to a millionth
SCALE_ATOL = 1e-4  # and the mass scale each k_mass implies, k_mass / k + 1


def _combined(parameters: str):
    """The combined scenario with the arm's weight in the model, identifying ``parameters``."""
    scenario = get_scenario("combined")
    return on_kr270(dataclasses.replace(scenario, parameters=parameters,
                                        model=ModelSpec(gravity=True)))


@pytest.fixture(scope="module")
def campaign():
    """Noise-free measurements of a deviating truth whose masses are 10 % heavier than stated,
    at random poses loaded up to the rating; the truth's SMR at the test pose."""
    scenario = _combined("paper9+elastostatic5+mass")
    robot = scenario.robot
    rng = np.random.default_rng(22)
    deviation = Deviation(scenario.parameters.geometric,
                          rng.normal(0.0, 0.5, len(scenario.parameters.geometric)) * np.where(
                              np.array(scenario.parameters.geometric.units) == "mm", 1.0, 1e-3))
    truth = TrueRobot(deviation, robot.compliance_rad_per_Nm, gravity=True, mass_scale=MASS_SCALE)
    simulated = SimulatedRobot.with_cell_loads(truth, robot)
    plan = random_experiments(robot, POSES, rng, scenario.max_force_N)
    measured = LaserTracker(0.0).measure(simulated, plan, rng)
    test = PoseSet(scenario.test_pose_rad[None], Wrench(scenario.test_force_N[None], np.zeros((1, 3))))
    return scenario, truth, measured, test, simulated.smr_positions_mm(test)[0]


def test_identified_k_mass_is_the_truths_compliance_times_its_mass_error(campaign):
    scenario, truth, measured, _, _ = campaign
    result = identify(measured, scenario)
    assert result.converged and result.rms_mm < 1e-8
    params = result.parameters
    k = result.estimate[params.mask("compliance")]
    k_mass = result.estimate[params.mask("mass")]
    true_k = truth.compliances_rad_per_Nm[[s.index for s in params.compliances.specs]]
    np.testing.assert_allclose(k, true_k, rtol=K_RTOL, atol=0)
    np.testing.assert_allclose(k_mass / k + 1.0, MASS_SCALE, rtol=0, atol=SCALE_ATOL)


def test_with_the_masses_identified_the_test_pose_is_calibrated_and_without_it_is_not(
        campaign, tmp_path):
    """The identified model, through identified.csv, predicts the truth's SMR at the test pose
    to 1e-6 mm; with the masses assumed (k_mass held at 0) the compliances absorb the weight's
    error and the test pose keeps far more of it."""
    scenario, _, measured, test, true_mm = campaign
    path = tmp_path / "identified.csv"
    write_identified_model(path, IdentifiedModel.of(identify(measured, scenario),
                                                             scenario))
    model = read_identified_model(path)
    assert model.parameters.masses.names == ("j2.k_mass", "j3.k_mass", "j4.k_mass",
                                             "j5.k_mass", "j6.k_mass")
    before = dataclasses.replace(model, estimate=np.zeros(len(model.estimate)))
    after_mm = np.linalg.norm(model.predict_mm(test)[0] - true_mm)
    before_mm = np.linalg.norm(before.predict_mm(test)[0] - true_mm)
    assumed = _combined("paper9+elastostatic5")
    fit = identify(measured, assumed, accept_residuals=True)
    assumed_mm = np.linalg.norm(IdentifiedModel.of(fit, assumed).predict_mm(test)[0]
                                - true_mm)
    assert after_mm < 1e-6 < 0.5 < before_mm
    assert assumed_mm > 1e3 * after_mm


def test_the_mass_family_needs_the_arms_weight_and_compliances_and_no_truth_deviates_in_it():
    with pytest.raises(InputError, match=r"\[model\] gravity = false.*set \[model\] gravity"):
        dataclasses.replace(get_scenario("combined"), parameters="paper9+elastostatic5+mass")
    with pytest.raises(InputError, match="selects no compliance"):
        _combined("paper9+mass")
    with pytest.raises(InputError, match=r"masses' sag.*\[truth\] mass_scale"):
        TruthSpec(deviating="paper9+masses")


def test_the_criterions_k_mass_columns_are_the_models_sag_by_central_differences():
    """What ρ0 and the planners see of a k_mass (B at nominal, the weight's column -v_j g_j)
    against central differences of the estimator's joint statics at nominal."""
    scenario = _combined("paper9+elastostatic5+mass")
    problem = PlanningProblem(scenario, 7)
    q, force = problem.sample_experiments(np.random.default_rng(5), 7)
    b = Objective(problem).observation(q, force)
    model = EstimatorModel.nominal(scenario.parameters, scenario.robot,
                                   weight=ArmWeight.of(scenario.model, scenario.robot))
    wrench = Wrench(force[:, None] * LOAD_DIRECTION, np.zeros((7, 3)))
    step = 1e-9  # [rad/(N*m)]: a thousandth of the KR 270's compliances
    for col in np.flatnonzero(scenario.parameters.mask("mass")):
        e = np.zeros(len(scenario.parameters))
        e[col] = step
        fd = (model.predict_mm(e, q, wrench) - model.predict_mm(-e, q, wrench)) / (2 * step)
        np.testing.assert_allclose(b[..., col], fd, rtol=0, atol=1e-6 * np.abs(fd).max())
        assert np.abs(fd).max() > 1.0  # not a column both sides leave at 0 [mm per rad/(N*m)]


@pytest.mark.parametrize("variable", ["joint angles", "loads"])
def test_rho0_gradient_with_the_masses_identified_matches_central_differences(variable):
    problem = PlanningProblem(_combined("paper9+elastostatic5+mass"), 7)
    objective = Objective(problem)
    q, force = problem.sample_experiments(np.random.default_rng(13), 7)
    force = np.clip(force, 100.0, 2500.0)  # inside the bounds, so both sides are defined
    _, dq, df = objective.rho0_squared_gradient(q, force)
    if variable == "loads":
        analytic, x, step = df, force, 1e-3
        value = lambda f: objective.rho0_mm(np.broadcast_to(q, f.shape + (6,)), f) ** 2  # noqa: E731
    else:
        analytic, x, step = dq, q, 1e-6
        value = lambda a: objective.rho0_mm(a, force) ** 2  # noqa: E731
    eye = np.eye(x.size).reshape((x.size,) + x.shape) * step
    numeric = ((value(x + eye) - value(x - eye)) / (2 * step)).reshape(x.shape)
    assert np.linalg.norm(analytic - numeric) < 1e-6 * np.linalg.norm(numeric)


def test_predict_and_compensate_take_the_identified_masses(campaign, tmp_path, capsys):
    """Through identified.csv and the commands: predict puts the SMR at the truth's test-pose
    position, and compensate's commands put the truth's SMR on a target under the test load."""
    scenario, _, measured, test, true_mm = campaign
    robot = scenario.robot
    path = tmp_path / "identified.csv"
    write_identified_model(path, IdentifiedModel.of(identify(measured, scenario), scenario))
    test.to_frame(robot).to_csv(tmp_path / "test.csv", index=False)
    assert predict.main(["--identified", str(path), "--poses", str(tmp_path / "test.csv"),
                         "--out", str(tmp_path / "predicted.csv")]) == 0
    predicted = pd.read_csv(tmp_path / "predicted.csv")[list(POSITION_COLUMNS)].to_numpy()
    assert np.linalg.norm(predicted[0] - true_mm) < 1e-6
    simulated = SimulatedRobot.with_cell_loads(campaign[1], robot)
    # a target 50 mm from the test pose's SMR, under the test load, the test pose the seed
    target_mm = true_mm + [30.0, -30.0, 20.0]
    targets = test.to_frame(robot).assign(**dict(zip(POSITION_COLUMNS, target_mm, strict=True)))
    targets.to_csv(tmp_path / "targets.csv", index=False)
    assert compensate.main(["--identified", str(path), "--targets", str(tmp_path / "targets.csv"),
                            "--frame", "base", "--out", str(tmp_path / "commands.csv")]) == 0
    capsys.readouterr()
    commands = PoseSet.read_csv(tmp_path / "commands.csv", robot, allow_extra=True)
    reached = simulated.smr_positions_mm(commands)
    np.testing.assert_allclose(reached[0], target_mm, rtol=0, atol=1e-6)


def test_export_scales_the_files_masses_by_the_scale_the_joints_agree_on(campaign):
    """The noise-free identification's joints say 1.1 each: the file's links and tool weigh
    1.1 times the robot file's. Joints that disagree beyond their errors are refused."""
    scenario, _, measured, _, _ = campaign
    model = IdentifiedModel.of(identify(measured, scenario), scenario)
    calibrated = calibrated_robot(model)
    assert calibrated.mass_scale == pytest.approx(MASS_SCALE, abs=SCALE_ATOL)
    nominal, scaled = scenario.robot.spec().compile(), calibrated.compile()
    links = [nominal.body(name).id for name in ("base_link", "link_2", "link_5")]
    np.testing.assert_allclose(scaled.body_mass[links], MASS_SCALE * nominal.body_mass[links],
                               rtol=SCALE_ATOL)
    assert calibrated.tool.mass_kg == pytest.approx(MASS_SCALE * model.weight.gravity.tool.mass_kg,
                                                    rel=SCALE_ATOL)
    off = model.estimate.copy()
    j3 = model.parameters.index("j3.k_mass")
    off[j3] += 10 * model.std[j3]
    with pytest.raises(InputError, match="different mass scales"):
        calibrated_robot(dataclasses.replace(model, estimate=off))


def test_without_loads_the_minimal_set_names_k_mass_merged_into_its_compliance():
    """Unloaded, a joint's spring answers the weight alone: the data see k (1 + s - 1) = k s, and
    k_mass merges into k, except at A2 where the compensator's torque, which no mass scales,
    tells them apart. A scenario that keeps the merged pairs is refused, naming them."""
    robot = on_kr270("combined").robot
    reduced = minimal_of(robot, robot.parameter_set("elastostatic5+mass"), 0.0,
                         ArmWeight.nominal(robot))
    assert reduced.identifiable.names == ("k2", "k3", "k4", "k5", "k6", "j2.k_mass")
    assert reduced.combinations["k3"] == "k3 + j3.k_mass"
    unloaded = dataclasses.replace(get_scenario("combined"), parameters="elastostatic5+mass",
                                   max_force_N=0.0, test_force_N=(0.0, 0.0, 0.0),
                                   model=ModelSpec(gravity=True))
    with pytest.raises(InputError, match="j3.k_mass merges into k3"):
        on_kr270(unloaded)
