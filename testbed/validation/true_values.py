"""The truth's values of the identified parameters, for reports that put estimates beside them.

Three things make this more than a lookup in the truth's deviation:

- compliances are the truth's springs, not deviations;
- the base frame's placement (``base.x_mm`` … ``base.rot_z_rad``) is not the robot's: it follows
  from where the truth's tracker really stands, T(δ) = T_nominal⁻¹ T_true in the tracker frame
  (docs/cell.md): Rot(δ) = R_nom R_trueᵀ, t = h_nom − Rot(δ) h_true;
- a minimal set's parameter stands for a combination (``d1' = d1 + base.z_mm``): its true value is
  the one with which the model reproduces the truth, found by a noise-free fit to the truth's SMR
  (:func:`_fitted_values`); to first order that is the combination x_b + β x_d of the true values.

Only validation and reports use these numbers; the estimator never sees them.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from testbed.robot.parameters import ParameterSet
from testbed.scenario.scenario_on_robot import ScenarioOnRobot
from testbed.scenario.tracker import xyz_angles
from testbed.truth.laser_tracker import TrackerPlacement
from testbed.truth.true_robot import TrueRobot

_FIT_POSES = 200  # random poses of the noise-free fit: several per parameter, over the workspace
_FIT_SEED = 0


def _true_frame_values(placement: TrackerPlacement | None, scenario: ScenarioOnRobot) -> np.ndarray:
    """The base frame's true placement (x, y, z [mm], a, b, c [rad]) in the tracker's nominal view,
    shape (6,); zero when the tracker stands where the scenario says."""
    if placement is None:
        return np.zeros(6)
    nominal = TrackerPlacement.nominal(scenario.tracker)
    turn = nominal.rotation @ placement.rotation.T
    shift = nominal.position_mm - turn @ placement.position_mm
    return np.concatenate([shift, xyz_angles(turn)])


def true_values(truth: TrueRobot, params: ParameterSet, scenario: ScenarioOnRobot) -> np.ndarray:
    """The truth's value of each parameter of ``params``, shape (p,), in its unit.

    Parameters of a reduced (minimal) set take the truth's value of the combination they stand for
    (``scenario.reduction``).
    """
    if scenario.reduction is None and not scenario.tracker.in_tracker_frame:
        return _raw_values(truth, params, scenario)
    return _fitted_values(truth, params, scenario)


def _fitted_values(truth: TrueRobot, params: ParameterSet, scenario: ScenarioOnRobot) -> np.ndarray:
    """The identified parameters' values that reproduce the truth: a noise-free fit to the truth's
    SMR, as its tracker sees it, at ``_FIT_POSES`` random loaded poses.

    Merged parameters stand for their combination only to first order (x_b + β x_d): the base's z
    merged into d1, say, shifts along the base's tilted z axis, so the first-order truth of
    ``base.x_mm`` is off by the z shift times the tilt (0.05 mm for 10 mm and 0.3°). The fit is
    the convention exactly: the values with which the model and the truth coincide.
    """
    from testbed.estimator.arm_weight import ArmWeight
    from testbed.estimator.estimator_model import EstimatorModel
    from testbed.estimator.gauss_newton import levenberg_marquardt
    from testbed.estimator.measurement_frame import MeasurementFrame
    from testbed.estimator.minimal_set import random_experiments
    from testbed.truth.laser_tracker import LaserTracker
    from testbed.truth.simulated_robot import SimulatedRobot

    robot = scenario.robot
    force = scenario.max_force_N if params.mask("compliance").any() else 0.0
    experiments = random_experiments(robot, _FIT_POSES, np.random.default_rng(_FIT_SEED), force)
    tracker = LaserTracker(0.0, frame=scenario.tracker.frame,
                           placement=truth.tracker or TrackerPlacement.nominal(scenario.tracker))
    simulated = SimulatedRobot.with_cell_loads(truth, robot)
    measured = tracker.in_own_frame(simulated.smr_positions_mm(experiments))
    model = EstimatorModel.nominal(params, robot, frame=MeasurementFrame.of(scenario.tracker),
                                   weight=ArmWeight.of(scenario.model, robot))
    return levenberg_marquardt(model, experiments, measured[None]).estimate[0]


def _raw_values(truth: TrueRobot, params: ParameterSet, scenario: ScenarioOnRobot) -> np.ndarray:
    deviation = truth.deviation.as_dict()
    frame = _true_frame_values(truth.tracker, scenario)
    out = []
    for spec in params.specs:
        if spec.kind == "compliance":
            out.append(float(truth.compliances_rad_per_Nm[spec.index]))
        elif spec.kind == "mass":  # k (s - 1): the sag of masses s times the nominal ones
            out.append(float(truth.compliances_rad_per_Nm[spec.index] * (truth.mass_scale - 1)))
        elif spec.kind == "frame":
            out.append(float(frame[spec.axis]))
        else:
            out.append(deviation.get(spec.name, 0.0))
    return np.array(out)


def beside_truth(identified: pd.DataFrame, truth: TrueRobot,
                 scenario: ScenarioOnRobot) -> pd.DataFrame:
    """An identified table (``parameter, estimate, …``) with the truth's values as ``truth``."""
    params = scenario.robot.parameter_set(list(identified["parameter"]))
    return identified.assign(truth=true_values(truth, params, scenario))
