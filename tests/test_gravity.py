"""The estimator's gravity torques g(q) against the two engines, and their derivative.

References: MuJoCo's ``qfrc_bias`` at rest (of the robot file, and of the truth's model carrying
the calibration tool and a geometric deviation), pinocchio's ``computeGeneralizedGravity`` and
``computeGeneralizedGravityDerivatives``, central differences, and the closed form of a payload's
weight at the SMR (J^T of the weight).
"""

from __future__ import annotations

import re

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from reference_engines import every_geometric_parameter, random_deviation
from robot_files import ASSET_ARMS, TEST_ARM_XML, write_test_arm

from testbed.errors import ModelFileError
from testbed.estimator.elastostatic import joint_torques_Nm
from testbed.estimator.gravity import GravityModel
from testbed.estimator.serial_chain import SerialChain
from testbed.robot.robot_model import load_robot
from testbed.robot.tool_mass import ToolMass, calibration_tool
from testbed.robot.wrench import Wrench
from testbed.truth.gravity_loads import GravityLoads
from testbed.truth.simulated_robot import build_model
from testbed.truth.true_robot import TrueRobot

AGREEMENT_NM = 1e-9


def mujoco_bias(model: mujoco.MjModel, q_rad: np.ndarray) -> np.ndarray:
    """MuJoCo's qfrc_bias at rest, one configuration per call, shape (m, n), in [N*m]."""
    data = mujoco.MjData(model)
    out = np.empty_like(q_rad)
    for i, q in enumerate(q_rad):
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        out[i] = data.qfrc_bias
    return out


def pinocchio_gravity(model, q_rad: np.ndarray):
    """pinocchio's g(q) and dg/dq, one configuration per call."""
    data = model.createData()
    g = np.array([pin.computeGeneralizedGravity(model, data, q) for q in q_rad])
    dg = np.array([pin.computeGeneralizedGravityDerivatives(model, data, q) for q in q_rad])
    return g, dg


@pytest.fixture(scope="module", params=[*ASSET_ARMS, "test_arm"])
def arm(request, tmp_path_factory):
    if request.param == "test_arm":
        return load_robot(write_test_arm(tmp_path_factory.mktemp("gravity_arm")))
    return load_robot(ASSET_ARMS[request.param])


def test_holding_torques_match_mujoco_and_pinocchio_at_100_poses(arm, rng):
    """Every arm of assets/ and the test arm (a slide, a ref, offset anchors, a fixed body)."""
    q = arm.random_configurations(rng, 100)
    g = GravityModel.from_robot(arm).holding_torques_Nm(SerialChain.from_robot(arm).forward(q))
    mujoco_g = mujoco_bias(mujoco.MjModel.from_xml_path(str(arm.mjcf_path)), q)
    pinocchio_g, _ = pinocchio_gravity(arm.pinocchio_model(), q)
    assert np.abs(g - mujoco_g).max() < AGREEMENT_NM
    assert np.abs(g - pinocchio_g).max() < AGREEMENT_NM
    assert np.abs(g).max() > 1.0  # the arm really weighs


def test_derivative_matches_pinocchio_and_central_differences(arm, rng):
    q = arm.random_configurations(rng, 20)
    chain, gravity = SerialChain.from_robot(arm), GravityModel.from_robot(arm)
    analytic = gravity.holding_torques_derivative(chain.forward(q))
    _, pinocchio_dg = pinocchio_gravity(arm.pinocchio_model(), q)
    scale = np.abs(pinocchio_dg).max()
    np.testing.assert_allclose(analytic, pinocchio_dg, rtol=0, atol=1e-12 * scale)
    step = 1e-6
    for k in range(arm.n_joints):
        e = step * np.eye(arm.n_joints)[k]
        plus, minus = (gravity.holding_torques_Nm(chain.forward(q + sign * e)) for sign in (1, -1))
        np.testing.assert_allclose(analytic[..., k], (plus - minus) / (2 * step), rtol=0,
                                   atol=1e-7 * scale, err_msg=f"d/dq{k + 1}")
    np.testing.assert_array_equal(analytic, np.swapaxes(analytic, -1, -2))  # a Hessian


def test_calibration_tool_and_deviation_match_the_truths_mujoco_model(robot, chain, rng):
    """The 5 kg tool replaces tool0's 3.5 kg in both; every geometric parameter deviates."""
    deviation = random_deviation(rng, every_geometric_parameter(robot).names, scale=20.0)
    tool = calibration_tool(robot)
    model = build_model(TrueRobot(deviation, robot.compliance_rad_per_Nm, gravity=True), robot,
                        GravityLoads(tool=tool))
    q = robot.random_configurations(rng, 100)
    g = GravityModel.from_robot(robot, tool).holding_torques_Nm(chain.forward(q, deviation))
    assert np.abs(g - mujoco_bias(model, q)).max() < AGREEMENT_NM
    plain = GravityModel.from_robot(robot).holding_torques_Nm(chain.forward(q, deviation))
    assert np.abs(g - plain).max() > 10.0  # 1.5 kg more, 250 mm further out: tens of N*m


def test_the_files_own_tool_as_a_tool_mass_changes_nothing(robot, chain, rng):
    q = robot.random_configurations(rng, 50)
    pose = chain.forward(q)
    files = GravityModel.from_robot(robot, ToolMass(3.5, (40.0, 0.0, 120.0)))  # tool0's inertial
    np.testing.assert_allclose(files.holding_torques_Nm(pose),
                               GravityModel.from_robot(robot).holding_torques_Nm(pose),
                               rtol=0, atol=1e-10)
    np.testing.assert_allclose(files.link_mass_kg[-1], 8.0, rtol=1e-14)  # link_6 alone
    np.testing.assert_allclose(files.link_com_mm[-1], [215.0, 0.0, 0.0], atol=1e-11)


def test_payload_is_its_weight_held_at_the_smr(robot, chain, rng):
    """A point mass m at the SMR adds -J^T (m γ): a force at the SMR, as the truth applies it."""
    q = robot.random_configurations(rng, 30)
    deviation = random_deviation(rng, ["smr.x_mm", "smr.z_mm", "d6", "theta6"], scale=10.0)
    pose = chain.forward(q, deviation)
    payload_kg = rng.uniform(0.0, 270.0, 30)
    gravity = GravityModel.from_robot(robot, calibration_tool(robot))
    weight = Wrench(payload_kg[:, None] * gravity.gravity_m_per_s2, np.zeros((30, 3)))
    added = gravity.holding_torques_Nm(pose, payload_kg) - gravity.holding_torques_Nm(pose)
    np.testing.assert_allclose(added, -joint_torques_Nm(pose, weight), rtol=0, atol=1e-9)
    step = 1e-6
    for k in range(robot.n_joints):
        e = step * np.eye(robot.n_joints)[k]
        plus, minus = (gravity.holding_torques_Nm(chain.forward(q + sign * e, deviation), payload_kg)
                       for sign in (1, -1))
        np.testing.assert_allclose(gravity.holding_torques_derivative(pose, payload_kg)[..., k],
                                   (plus - minus) / (2 * step), rtol=0, atol=1e-3)


def test_any_leading_batch_shape(robot, chain, rng):
    q = robot.random_configurations(rng, 24).reshape(2, 3, 4, 6)
    payload_kg = rng.uniform(0, 100, (3, 1))
    gravity = GravityModel.from_robot(robot, calibration_tool(robot))
    g = gravity.holding_torques_Nm(chain.forward(q), payload_kg)
    dg = gravity.holding_torques_derivative(chain.forward(q), payload_kg)
    assert g.shape == (2, 3, 4, 6) and dg.shape == (2, 3, 4, 6, 6)
    flat = gravity.holding_torques_Nm(chain.forward(q.reshape(-1, 6)),
                                      np.broadcast_to(payload_kg, (2, 3, 4)).reshape(-1))
    np.testing.assert_allclose(g.reshape(-1, 6), flat, rtol=1e-14, atol=1e-10)


def test_a_tool_mass_needs_a_tool_body(tmp_path):
    """An arm whose SMR sits on its last link has no tool body for the tool's mass to replace."""
    xml = re.sub(r'<body name="tool0".*?</body>', '<site name="smr" pos="0.1 0 0" size="0.01"/>',
                 TEST_ARM_XML, flags=re.S)
    path = tmp_path / "no_tool.xml"
    path.write_text(xml)
    arm = load_robot(path)
    with pytest.raises(ModelFileError, match="no tool body"):
        GravityModel.from_robot(arm, ToolMass(5.0, (0.0, 0.0, 0.0)))
    GravityModel.from_robot(arm)  # without a tool mass the file's masses are all there is
