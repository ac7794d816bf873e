"""The truth's values of the identified parameters, for reports that put estimates beside them.

Three things make this more than a lookup in the truth's deviation:

- compliances are the truth's springs, not deviations;
- the base frame's placement (``base.x_mm`` … ``base.rot_z_rad``) is not the robot's: it follows
  from where the truth's tracker really stands, T(δ) = T_nominal⁻¹ T_true in the tracker frame
  (docs/cell.md): Rot(δ) = R_nom R_trueᵀ, t = h_nom − Rot(δ) h_true;
- a minimal set's parameter stands for a combination (``d1' = d1 + base.z_mm``): its true value is
  that combination of the true values, x_b' = x_b + β x_d, exact to first order in the deviations
  (the factorisation's merges are linear).

Only validation and reports use these numbers; the estimator never sees them.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from testbed.robot.parameters import ParameterSet
from testbed.robot.robot_model import RobotModel
from testbed.scenario import Scenario
from testbed.scenario.tracker import xyz_angles
from testbed.truth.laser_tracker import TrackerPlacement
from testbed.truth.true_robot import TrueRobot


def true_frame_values(placement: TrackerPlacement | None, scenario: Scenario) -> np.ndarray:
    """The base frame's true placement (x, y, z [mm], a, b, c [rad]) in the tracker's nominal view,
    shape (6,); zero when the tracker stands where the scenario says."""
    if placement is None:
        return np.zeros(6)
    nominal = TrackerPlacement.nominal(scenario.tracker)
    turn = nominal.rotation @ placement.rotation.T
    shift = nominal.position_mm - turn @ placement.position_mm
    return np.concatenate([shift, xyz_angles(turn)])


def true_values(truth: TrueRobot, params: ParameterSet, scenario: Scenario,
                robot: RobotModel) -> np.ndarray:
    """The truth's value of each parameter of ``params``, shape (p,), in its unit.

    Parameters of a reduced (minimal) set take the truth's value of the combination they stand for
    (:meth:`Scenario.reduction_for` ``robot``).
    """
    reduction = scenario.reduction_for(robot)
    names = reduction.factorisation.names if reduction is not None else params.names
    full = robot.parameter_set(list(names))
    values = _raw_values(truth, full, scenario)
    if reduction is not None:
        result = reduction.factorisation
        ordered = np.array([values[full.index(name)] for name in result.names])
        base = dict(zip(result.base_names, result.base_values(ordered), strict=True))
        return np.array([base[name] for name in params.names])
    return values


def _raw_values(truth: TrueRobot, params: ParameterSet, scenario: Scenario) -> np.ndarray:
    deviation = truth.deviation.as_dict()
    frame = true_frame_values(truth.tracker, scenario)
    out = []
    for spec in params.specs:
        if spec.kind == "compliance":
            out.append(float(truth.compliances_rad_per_Nm[spec.index]))
        elif spec.kind == "frame":
            out.append(float(frame[spec.axis]))
        else:
            out.append(deviation.get(spec.name, 0.0))
    return np.array(out)


def beside_truth(identified: pd.DataFrame, truth: TrueRobot, scenario: Scenario,
                 robot: RobotModel) -> pd.DataFrame:
    """An identified table (``parameter, estimate, …``) with the truth's values as ``truth``."""
    params = robot.parameter_set(list(identified["parameter"]))
    return identified.assign(truth=true_values(truth, params, scenario, robot))
