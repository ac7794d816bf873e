"""The estimator under the arm's weight: its joint statics against MuJoCo's truth, its exact
Jacobian, the planners' B and gradient, and what the cell's Monte-Carlo says of it.

References, independent of the code under test: MuJoCo's static solve of the truth carrying the
links, the 5 kg calibration tool and the A2 compensator (its own joint spring); central
differences of the model's predictions and of ρ0²; the truth's own parameters; Monte-Carlo
intervals of the error at the test pose; the rank-revealing factorisation of the columns.
"""

from __future__ import annotations

import numpy as np
import pytest
from reference_engines import assert_jacobian_matches_central_differences
from robot_files import ASSET_ARMS, COSTLY_TEST_ARMS, write_test_arm

from testbed.estimator.arm_weight import ArmWeight
from testbed.estimator.estimator_model import EstimatorModel
from testbed.estimator.serial_chain import SerialChain
from testbed.pose_set import PoseSet
from testbed.robot.parameters import Deviation
from testbed.robot.robot_model import load_robot
from testbed.robot.wrench import Wrench
from testbed.truth.simulated_robot import SimulatedRobot
from testbed.truth.true_robot import TrueRobot

ARMS = [*COSTLY_TEST_ARMS, "test_arm"]


@pytest.fixture(scope="module", params=ARMS)
def arm(request, tmp_path_factory):
    if request.param == "test_arm":
        return load_robot(write_test_arm(tmp_path_factory.mktemp("weight_arm")))
    return load_robot(ASSET_ARMS[request.param])


MASS_SCALE = 1.1  # the truth's links and tool weigh this times the file's masses


def _values(arm, rng, params):
    """Lengths N(0, 0.5 mm), angles N(0, 1 mrad), the file's compliances, and each k_mass of
    masses ``MASS_SCALE`` times the file's: k (s - 1)."""
    out = []
    for spec in params.specs:
        if spec.kind == "compliance":
            out.append(arm.compliance_rad_per_Nm[spec.index])
        elif spec.kind == "mass":
            out.append(arm.compliance_rad_per_Nm[spec.index] * (MASS_SCALE - 1.0))
        else:
            out.append(rng.normal(0, 0.5 if spec.unit == "mm" else 1e-3))
    return np.array(out)


def _moderate_force_N(arm) -> float:
    """A force that deflects the most compliant joint by about 1 mrad at full reach."""
    return 1e-3 / (arm.compliance_rad_per_Nm.max() * arm.reach_mm / 1000.0)


def _loads(arm, rng, n):
    """Forces up to :func:`_moderate_force_N` on the SMR, a third of the experiments unloaded."""
    f = rng.uniform(-1.0, 1.0, (n, 3)) * _moderate_force_N(arm)
    f[: n // 3] = 0.0
    return Wrench(f, np.zeros((n, 3)))


def test_estimator_with_the_truths_parameters_reproduces_the_truth_under_its_weight(arm, rng):
    """The truth's links and tool weigh ``MASS_SCALE`` times the file's masses: the model with
    the nominal masses and each k_mass = k (s - 1) sags as MuJoCo's truth does."""
    params = arm.parameter_set([s.name for s in arm.parameters.specs if s.kind != "frame"])
    x = _values(arm, rng, params)
    geometric = params.geometric
    deviation = Deviation(geometric, x[: len(geometric)])
    truth = TrueRobot(deviation, arm.compliance_rad_per_Nm, gravity=True)
    q = arm.random_configurations(rng, 20)
    experiments = PoseSet(q, _loads(arm, rng, 20))
    simulated = SimulatedRobot.with_cell_loads(truth, arm, mass_scale=MASS_SCALE)
    measured = simulated.smr_positions_mm(experiments)
    chain = SerialChain.from_robot(arm)
    weighed = EstimatorModel(chain, params, weight=ArmWeight.nominal(arm))
    springs = ~params.mask("mass")
    weightless = EstimatorModel(chain, params.geometric.names + params.compliances.names)
    nominal_masses = x * springs  # k_mass = 0: the file's masses
    np.testing.assert_allclose(weighed.predict_mm(x, q, experiments.wrench), measured, rtol=0,
                               atol=1e-8)
    predicted = weighed.predict_mm(nominal_masses, q, experiments.wrench)
    sag = predicted - weightless.predict_mm(x[springs], q, experiments.wrench)
    assert np.abs(sag).max() > 0.05  # the weight moves the SMR by far more than the tolerance
    # and the masses' 10 % by a tenth of the sag, far more than the tolerance too
    assert np.abs(measured - predicted).max() > 0.05 * np.abs(sag).max()
    assert np.any(simulated.model.jnt_stiffness) == (arm.mjcf_path.name == "kr270.xml")


@pytest.mark.parametrize("loaded", [True, False], ids=["loaded", "own weight alone"])
def test_jacobian_under_the_weight_matches_central_differences(arm, rng, loaded):
    """Every parameter, the base frame's too; the weight's lever arms change with the geometry."""
    params = arm.parameter_set([s.name for s in arm.parameters.specs])
    model = EstimatorModel(SerialChain.from_robot(arm), params, weight=ArmWeight.nominal(arm))
    x = _values(arm, rng, params)
    q = arm.random_configurations(rng, 4)
    force = _moderate_force_N(arm) * loaded
    wrench = Wrench(rng.uniform(-force, force, (4, 3)), rng.uniform(-0.1, 0.1, (4, 3)) * force)
    assert_jacobian_matches_central_differences(model, x, q, wrench,
                                                1e-3 * arm.compliance_rad_per_Nm.max())
