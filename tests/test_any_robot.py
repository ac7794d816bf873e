"""Every robot the testbed reads: both engines, the estimator's chain and its Jacobians agree.

Run on the four arms of assets/ and on a test arm with a slide, axes off the coordinate axes,
offset joint anchors and a rigid joint (tests/robot_files.py). The references are independent of
the code under test: MuJoCo and pinocchio themselves (one configuration per call), central
differences of the perturbed MuJoCo model (perturbed through MjSpec and recompiled), and central
differences of the estimator's own predictions.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from reference_engines import (
    assert_jacobian_matches_central_differences,
    every_geometric_parameter,
    mujoco_points,
    pinocchio_points,
)
from robot_files import ASSET_ARMS, write_test_arm

from testbed.errors import ParameterError
from testbed.estimator.estimator_model import EstimatorModel
from testbed.estimator.geometric_jacobian import identification_jacobian
from testbed.estimator.observation import observation_matrix, observation_matrix_derivative
from testbed.estimator.serial_chain import SerialChain
from testbed.pose_set import PoseSet
from testbed.robot.parameters import Deviation
from testbed.robot.perturbation import perturb_pinocchio, perturb_spec
from testbed.robot.robot_model import load_robot
from testbed.robot.wrench import Wrench
from testbed.truth.simulated_robot import SimulatedRobot
from testbed.truth.true_robot import TrueRobot

ARMS = [*ASSET_ARMS, "test_arm"]
AGREEMENT_MM = 1e-9


@pytest.fixture(scope="module", params=ARMS)
def arm(request, tmp_path_factory):
    if request.param == "test_arm":
        return load_robot(write_test_arm(tmp_path_factory.mktemp("test_arm")))
    return load_robot(ASSET_ARMS[request.param])


@pytest.fixture(scope="module")
def arm_chain(arm):
    return SerialChain.from_robot(arm)


def _deviation(arm, rng, params=None, scale=1.0) -> Deviation:
    """Every parameter of ``params`` deviating: lengths by about 0.5 mm, angles by about 1 mrad."""
    params = params or every_geometric_parameter(arm)
    lengths = np.array(params.units) == "mm"
    return Deviation(params, scale * np.where(lengths, rng.normal(0, 0.5, len(params)),
                                              rng.normal(0, 1e-3, len(params))))


def _moderate_force_N(arm) -> float:
    """A load that deflects the most compliant joint by about 1 mrad at full reach."""
    return 1e-3 / (arm.compliance_rad_per_Nm.max() * arm.reach_mm / 1000.0)


def test_mujoco_pinocchio_and_the_chain_agree_on_the_smr_over_1000_configurations(arm, arm_chain,
                                                                                  rng):
    q = arm.random_configurations(rng, 1000)
    from_mujoco = mujoco_points(mujoco.MjModel.from_xml_path(str(arm.mjcf_path)), q)
    from_pinocchio = pinocchio_points(arm.pinocchio_model(), q)
    from_chain = np.stack([arm_chain.position(q, "flange"), arm_chain.position(q)], axis=1)
    assert np.abs(from_mujoco - from_pinocchio).max() < AGREEMENT_MM
    assert np.abs(from_chain - from_pinocchio).max() < AGREEMENT_MM


def test_every_parameter_moves_both_engines_and_the_chain_alike(arm, arm_chain, rng):
    deviation = _deviation(arm, rng)
    q = arm.random_configurations(rng, 300)
    from_mujoco = mujoco_points(perturb_spec(arm.spec(), deviation, arm).compile(), q)
    from_pinocchio = pinocchio_points(perturb_pinocchio(arm.pinocchio_model(), deviation, arm), q)
    from_chain = np.stack([arm_chain.position(q, "flange", deviation),
                           arm_chain.position(q, "smr", deviation)], axis=1)
    nominal = pinocchio_points(arm.pinocchio_model(), q)
    assert np.abs(from_pinocchio - nominal).max() > 1.0  # the deviation moves the points by mm
    assert np.abs(from_mujoco - from_pinocchio).max() < AGREEMENT_MM
    assert np.abs(from_chain - from_pinocchio).max() < AGREEMENT_MM


def test_identification_jacobian_matches_central_differences_of_the_perturbed_mujoco_model(
        arm, arm_chain, rng):
    params = every_geometric_parameter(arm)
    q = arm.random_configurations(rng, 5)
    analytic = identification_jacobian(arm_chain, q, params)
    for col, spec in enumerate(params.specs):
        step = 1e-3 if spec.unit == "mm" else 1e-6
        e = np.zeros(len(params))
        e[col] = step
        plus, minus = (mujoco_points(perturb_spec(arm.spec(), Deviation(params, sign * e),
                                                  arm).compile(), q)[:, 1] for sign in (1, -1))
        np.testing.assert_allclose(analytic[:, :, col], (plus - minus) / (2 * step), rtol=0,
                                   atol=2e-6, err_msg=spec.name)


def test_observation_matrix_derivative_matches_finite_differences_in_the_joints(arm, arm_chain,
                                                                                rng):
    params = arm.parameter_set([s.name for s in arm.parameters.specs])  # geometry and springs
    q = arm.random_configurations(rng, 4)
    force = _moderate_force_N(arm)
    wrench = Wrench(rng.normal(0, force, (4, 3)), rng.normal(0, 0.1 * force, (4, 3)))
    analytic = observation_matrix_derivative(arm_chain.forward(q), wrench, params)
    step = 1e-6
    for k in range(arm.n_joints):
        e = np.zeros(arm.n_joints)
        e[k] = step
        plus, minus = (observation_matrix(arm_chain.forward(q + sign * e), wrench, params)
                       for sign in (1, -1))
        fd = (plus - minus) / (2 * step)
        scale = np.maximum(np.abs(fd).max(axis=(0, 1)), 1.0)  # a column that q_k leaves alone: 0
        np.testing.assert_array_less(np.abs(analytic[:, k] - fd).max(axis=(0, 1)) / scale, 1e-6,
                                     err_msg=f"d/dq{k + 1}")


def test_estimator_jacobian_at_a_deviated_loaded_model_matches_central_differences(arm, arm_chain,
                                                                                   rng):
    params = arm.parameter_set([s.name for s in arm.parameters.specs if s.kind != "mass"])
    geometric = _deviation(arm, rng, params.geometric)
    x = np.concatenate([geometric.values, arm.compliance_rad_per_Nm])
    q = arm.random_configurations(rng, 4)
    force = _moderate_force_N(arm)
    wrench = Wrench(rng.normal(0, force, (4, 3)), rng.normal(0, 0.1 * force, (4, 3)))
    assert_jacobian_matches_central_differences(EstimatorModel(arm_chain, params), x, q, wrench,
                                                1e-3 * arm.compliance_rad_per_Nm.max())


def test_estimator_with_the_truths_parameters_reproduces_the_simulated_robot(arm, arm_chain, rng):
    params = arm.parameter_set([s.name for s in arm.parameters.specs
                                if s.kind not in ("frame", "mass")])  # weightless: no masses
    deviation = _deviation(arm, rng, params.geometric)
    truth = TrueRobot(deviation, arm.compliance_rad_per_Nm)
    q = arm.random_configurations(rng, 20)
    force = 10 * _moderate_force_N(arm)
    experiments = PoseSet(q, Wrench(rng.normal(0, force, (20, 3)), np.zeros((20, 3))))
    simulated = SimulatedRobot(truth, arm).smr_positions_mm(experiments)
    x = np.concatenate([deviation.values, arm.compliance_rad_per_Nm])
    predicted = EstimatorModel(arm_chain, params).predict_mm(x, q, experiments.wrench)
    assert np.abs(simulated - arm_chain.position(q)).max() > 1.0
    np.testing.assert_allclose(predicted, simulated, rtol=0, atol=1e-8)


@pytest.mark.parametrize("name", ["ur5e", "iiwa14"])
def test_static_solve_and_physics_settle_agree_under_a_moderate_load(name):
    arm = load_robot(ASSET_ARMS[name])
    rng = np.random.default_rng(3)
    truth = TrueRobot(_deviation(arm, rng), arm.compliance_rad_per_Nm)
    q = arm.random_configurations(rng, 5)
    force = 10 * _moderate_force_N(arm)
    experiments = PoseSet(q, Wrench(rng.normal(0, force, (5, 3)),
                                          rng.normal(0, 0.05 * force, (5, 3))))
    simulated = SimulatedRobot(truth, arm)
    statics = simulated.equilibrium(experiments, "statics")
    settled = simulated.equilibrium(experiments, "settle")
    unloaded = simulated.equilibrium(PoseSet.unloaded(q)).smr_mm
    assert np.linalg.norm(statics.smr_mm - unloaded, axis=1).min() > 0.1  # the load deflects
    np.testing.assert_allclose(settled.smr_mm, statics.smr_mm, rtol=0, atol=1e-4)
    np.testing.assert_allclose(settled.qpos_rad, statics.qpos_rad, rtol=0, atol=1e-8)


def test_truth_file_of_any_robot_round_trips_with_its_generic_names(arm, rng, tmp_path):
    truth = TrueRobot(_deviation(arm, rng), arm.compliance_rad_per_Nm, metadata={"seed": 1})
    truth.write_json(tmp_path / "truth.json")
    back = TrueRobot.read_json(tmp_path / "truth.json", arm)
    assert back.to_dict() == truth.to_dict()
    np.testing.assert_array_equal(back.deviation.values, truth.deviation.values)
    keys = set(truth.to_dict()["deviation"])
    assert "smr.x_mm" in keys and "j2.rot_" in " ".join(keys)
    assert len(truth.to_dict()["compliances_rad_per_Nm"]) == arm.n_joints


def test_a_joint_the_file_leaves_rigid_gets_a_spring_when_the_truth_gives_it_one(tmp_path):
    arm = load_robot(write_test_arm(tmp_path))
    compliances = arm.compliance_rad_per_Nm.copy()
    assert compliances[3] == 0.0  # "roll" has no position servo
    compliances[3] = 2e-3
    q = np.stack([arm.test_q_rad, arm.test_q_rad + 0.1])
    experiments = PoseSet(q, Wrench(np.array([[0.0, 30.0, -40.0], [20.0, 0.0, 30.0]]),
                                          np.array([[0.5, 0.0, 1.0], [0.0, -1.0, 0.0]])))
    compliant = SimulatedRobot(TrueRobot.nominal(arm, compliances), arm)
    statics = compliant.equilibrium(experiments, "statics")
    np.testing.assert_allclose(compliant.equilibrium(experiments, "settle").smr_mm, statics.smr_mm,
                               rtol=0, atol=1e-4)
    rigid = SimulatedRobot(TrueRobot.nominal(arm), arm).equilibrium(experiments)
    np.testing.assert_array_equal(rigid.qpos_rad[:, 3], q[:, 3])  # held exactly at its command
    assert np.abs(statics.qpos_rad[:, 3] - q[:, 3]).min() > 1e-4


def test_slide_columns_are_in_mm_and_round_trip_exactly(tmp_path, rng):
    arm = load_robot(write_test_arm(tmp_path))
    experiments = PoseSet.unloaded(arm.random_configurations(rng, 20))
    frame = experiments.to_frame(arm)
    assert list(frame.columns[:4]) == ["q1_deg", "q2_mm", "q3_deg", "q4_deg"]
    np.testing.assert_allclose(frame["q2_mm"], 1000.0 * experiments.q_rad[:, 1], rtol=1e-15)
    back = PoseSet.from_frame(frame, arm)
    np.testing.assert_allclose(back.q_rad, experiments.q_rad, rtol=1e-15, atol=0)
    frame.loc[3, "q2_mm"] = 450.0
    with pytest.raises(ValueError, match=r"row 4: joint reach = 450.0000 mm is outside its range "
                                         r"\[-100, 300\] mm by 150.0000 mm"):
        PoseSet.from_frame(frame, arm)


def test_a_parameter_set_of_one_robot_is_refused_by_anothers_chain(arm_chain):
    other = load_robot(ASSET_ARMS["iiwa14"] if arm_chain.n_joints != 7 else ASSET_ARMS["ur5e"])
    with pytest.raises(ParameterError, match="belongs to"):
        identification_jacobian(arm_chain, np.zeros((1, arm_chain.n_joints)),
                                other.parameter_set("offsets"))
