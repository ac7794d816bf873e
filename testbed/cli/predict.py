"""``python -m testbed predict``: the identified model's SMR positions at any poses.

    python -m testbed predict --identified identified.csv --poses poses.csv
                              [--frame base|tracker] [--model-error on|off]
                              --out predicted.csv [--allow-extra-columns]

What a user needs to check a calibration on poses it was not fitted to: ``identified.csv`` as
``python -m testbed identify`` writes it (it names the robot, the parameters, the merges and the
frame) and a table of poses with the robot's joint columns ``q1_deg … qn_deg`` and optionally the
loads ``fx_N … mz_Nm`` (a plan). With loads, the positions are the deflected ones; a model
without joint compliances refuses loaded poses rather than predict them rigid.

``--frame``: ``tracker``, the tracker's frame with the identified registration applied (what the
tracker would read; refused for a model identified in the base frame), or ``base``, the robot's
base frame, the robot's parameters alone (registration not applied; a placement component merged
into a robot parameter, as the base's z into d1, stays in it). Default: the frame the model was
identified in. The output has the pose columns, ``x_mm y_mm z_mm`` and ``frame`` (the format of a
measurement file), then each position's uncertainty from the identified covariance Σ (the
parameters' standard errors and correlations, as identify wrote them): ``std_x_mm std_y_mm
std_z_mm``, the std of each coordinate of J Σ Jᵀ, and ``radius_95_mm``, the radius about the
prediction that holds the true position with 95 % probability
(:mod:`testbed.estimator.position_uncertainty`). A gravity model predicts with the arm's weight,
the tool's mass and the compensator exactly as fitted (``identified.csv`` records them); a file
that does not record them, or not the correlations, is refused with the fix: identify again.
When the identification ran a held-out check, ``identified.csv`` records the model's error at
a new pose that the check measured, τ per coordinate beyond the tracker's noise and the estimate's
error (:mod:`testbed.estimator.model_error`; its ``model_error_mm`` and ``model_error_source``);
the uncertainty columns then use J Σ Jᵀ + τ² I, the prediction's error about the true position at
a pose like the held-out ones (a new measurement adds the tracker's own noise to it), unless
``--model-error off`` (the estimate's error alone, as without a check). Everything is checked
before any work; the output is written atomically. The output's ``covariance`` column says which
covariance the model's standard errors come from (``identified.csv``'s ``covariance`` setting:
``stated`` σ, or ``scaled`` by σ̂; a file without it is read as stated) and ``model_error_mm``
the τ the uncertainty columns include (0: none); the printed summary says both, and τ's source.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from testbed.cli.common import reports_errors
from testbed.cli.options import TABLE_COLUMNS
from testbed.cli.outputs import check_outputs
from testbed.errors import InputError

_STD_COLUMNS = ("std_x_mm", "std_y_mm", "std_z_mm")
_RADIUS_COLUMN = "radius_95_mm"
_COVARIANCE_COLUMN = "covariance"  # stated or scaled: where the standard errors come from
_MODEL_ERROR_COLUMN = "model_error_mm"  # the τ in the uncertainty columns, 0 when none


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m testbed predict",
        description="Predict the SMR positions (deflected under loads) of an identified model at "
        "any poses, in the robot's base frame or the tracker's.",
    )
    parser.add_argument("--identified", required=True, type=Path,
                        help="the identified model, as python -m testbed identify writes it")
    parser.add_argument("--poses", required=True, type=Path, help=f"CSV with {TABLE_COLUMNS}")
    parser.add_argument("--allow-extra-columns", action="store_true",
                        help="ignore columns the poses do not use (default: an unknown column is "
                        "an error)")
    parser.add_argument("--frame", choices=("base", "tracker"), default=None,
                        help="base: the robot's base frame, registration not applied; tracker: "
                        "the tracker's, registration applied (default: the model's own frame)")
    parser.add_argument("--model-error", choices=("on", "off"), default="on",
                        help="on: the uncertainty includes the model's error at a new pose that "
                        "the identification's held-out check measured, when identified.csv "
                        "records one (default); off: the estimate's error alone")
    parser.add_argument("--out", required=True, type=Path, help="predicted positions CSV to write")
    return parser


@reports_errors
def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)

    import numpy as np

    from testbed.atomic import write_csv
    from testbed.cli.identification_report import covariance_label
    from testbed.estimator.identified_model_file import read_identified_model
    from testbed.estimator.position_uncertainty import PROBABILITY, axis_std_mm, radial_bound_mm
    from testbed.pose_set import FRAME_COLUMN, POSITION_COLUMNS, PoseSet

    check_outputs({"--out": args.out}, {"--identified": args.identified, "--poses": args.poses})
    model = read_identified_model(args.identified)
    frame = args.frame or model.frame_name
    if frame == "tracker" and model.frame_name == "base":
        raise InputError(f"--frame tracker: {args.identified} was identified from base-frame "
                         f"measurements (scenario '{model.scenario}') and has no tracker frame; "
                         f"use --frame base, or identify from tracker-frame measurements")
    experiments = PoseSet.read_csv(args.poses, model.robot,
                                         allow_extra=args.allow_extra_columns)
    if experiments.is_loaded and not model.parameters.mask("compliance").any():
        raise InputError(f"{args.poses}: the poses are loaded, but {args.identified} has no joint "
                         f"compliance to deflect the robot with (parameters "
                         f"{', '.join(model.parameters.names)}): drop the load columns, or "
                         f"identify a loaded scenario (elastostatic, combined, cell)")
    with_error = args.model_error == "on" and model.model_error is not None
    predicted, covariances = model.predict_with_covariance(experiments, frame, with_error)
    table = experiments.to_frame(model.robot)
    for column, values in zip(POSITION_COLUMNS, predicted.T, strict=True):
        table[column] = values
    table[FRAME_COLUMN] = frame
    for column, values in zip(_STD_COLUMNS, axis_std_mm(covariances).T, strict=True):
        table[column] = values
    table[_RADIUS_COLUMN] = radial_bound_mm(covariances, PROBABILITY)
    table[_COVARIANCE_COLUMN] = model.covariance
    table[_MODEL_ERROR_COLUMN] = model.model_error.std_mm if with_error else 0.0
    write_csv(args.out, table)
    where = "the robot's base frame" if frame == "base" else "the tracker's frame"
    weight = "weightless" if model.weight is None else "with the arm's weight as fitted"
    print(f"predicted the SMR at {len(experiments)} poses in {where} with {len(model.parameters)} "
          f"parameters of '{model.scenario}' ({weight}), each with its std and 95 % radius "
          f"(median {np.median(table[_RADIUS_COLUMN]):.4g} mm); wrote {args.out}")
    print(f"the model's standard errors: {covariance_label(model.covariance, model.covariance_scale)}")
    print(f"the model's error at a new pose: {_model_error_label(model, args.model_error)}")
    return 0


def _model_error_label(model, switch: str) -> str:
    """Which model error the uncertainty columns include, and where it comes from."""
    error = model.model_error
    if error is None:
        return ("none recorded (identified without a held-out check): the std and radius are the "
                "estimate's error alone; identify with --folds K to measure it")
    if switch == "off":
        return (f"left off (--model-error off; identified.csv records {error.std_mm:.5g} mm): "
                f"the std and radius are the estimate's error alone")
    return (f"{error.std_mm:.5g} mm per coordinate, in the std and radius, from {error.source}")
