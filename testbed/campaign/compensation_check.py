"""The calibration put to use and checked against the truth: the true robot driven by nominal and by
compensated commands.

The campaign knows what no real cell knows, where the robot really goes. So it drives its
simulated truth (MuJoCo, with the truth's deviations, compliance and weight) at two sets of
commands for the same targets, and the tracker reads where the SMR lands:

- the nominal commands: the joint targets a program written for the nominal model sends;
- the compensated commands: the controller angles :func:`testbed.estimator.compensation.compensate`
  finds on the identified model (``python -m testbed compensate``) for the positions the nominal
  model puts the SMR at those joint targets.

The targets are the test pose (with its load: the pose that matters, whose compensated commands
go to ``calibrated/compensated_test_pose.csv``) and :data:`TARGETS` random joint targets inside
the limits by :data:`_MARGIN_DEG`, unloaded, drawn from the seed's compensation stream. The RMS of
the compensated landings is set beside the interval the identified covariance predicts for it
(:func:`~testbed.estimator.compensation.landing_prediction`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from testbed.atomic import write_csv

TARGETS = 200  # random joint targets; the bench (python -m testbed.bench compensation) runs 1,000
_MARGIN_DEG = 10.0  # inside the joint limits, so that a compensated command is inside them too
_PROBABILITY = 0.99


def check_compensation(model, validation, simulated, tracker,
                       stream: np.random.SeedSequence, out: Path) -> dict:
    """Drive the truth at nominal and compensated commands of the identified ``model``; write the
    test pose's commands to ``out``; return what the record keeps (distances in [mm])."""
    from testbed.estimator.compensation import JointModel, compensate, landing_prediction
    from testbed.pose_set import PoseSet
    from testbed.robot.wrench import Wrench

    robot = model.robot
    joints = JointModel(model, model.frame_name)
    rng = np.random.default_rng(stream)
    margin = np.deg2rad(_MARGIN_DEG)
    random_q = rng.uniform(robot.lower_rad + margin, robot.upper_rad - margin,
                           (TARGETS, robot.n_joints))
    test = validation.test
    commands = PoseSet(np.vstack([test.q_rad, random_q]),
                       Wrench.from_array(np.vstack([test.wrench.as_array, np.zeros((TARGETS, 6))])))
    aimed = joints.nominal(commands)
    solution = compensate(joints, aimed, commands)
    reached = solution.reached

    def landing_mm(experiments) -> np.ndarray:
        return np.linalg.norm(tracker.in_own_frame(simulated.smr_positions_mm(experiments))
                              - aimed[reached], axis=1)

    kept = commands.rows(reached)
    driven = PoseSet(solution.q_rad[reached], kept.wrench)
    nominal, compensated = landing_mm(kept), landing_mm(driven)
    first_random = int(reached[0])  # the test pose, where reached, is the first row
    predicted = landing_prediction(model, driven.rows(np.arange(first_random, len(driven))),
                                   _PROBABILITY)
    _write_test_pose(out, robot, commands.rows([0]), PoseSet(solution.q_rad[:1], test.wrench),
                     bool(reached[0]), aimed[0])

    def rms(values: np.ndarray) -> float:
        return float(np.sqrt(np.mean(values**2)))

    return {"compensation": {
        "test_pose": {
            "reached": bool(reached[0]),
            "nominal_mm": float(nominal[0]) if reached[0] else None,
            "compensated_mm": float(compensated[0]) if reached[0] else None,
        },
        "targets": TARGETS,
        "reached": int(reached[1:].sum()),
        "nominal_rms_mm": rms(nominal[first_random:]),
        "compensated_rms_mm": rms(compensated[first_random:]),
        "compensated_max_mm": float(np.max(compensated[first_random:])),
        "predicted_rms_mm": predicted.rms_mm,
        "predicted_interval_mm": [predicted.low_mm, predicted.high_mm],
        "interval_probability": predicted.probability,
        "frame": model.frame_name,
    }}


def _write_test_pose(out: Path, robot, nominal, compensated, reached: bool,
                     target_mm: np.ndarray) -> None:
    """The test pose's nominal and compensated commands (controller angles, as a plan's rows, with
    its load) and the target both aim at, one row each."""
    table = pd.concat([nominal.to_frame(robot), compensated.to_frame(robot)], ignore_index=True)
    table.insert(0, "commands", ["nominal", "compensated" if reached else "not reached"])
    for axis, value in zip("xyz", target_mm, strict=True):
        table[f"target_{axis}_mm"] = value
    out.parent.mkdir(exist_ok=True)
    write_csv(out, table, float_format="%.17g")
