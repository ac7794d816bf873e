"""``python -m testbed identify``: identify a scenario's parameters from tracker measurements.

    python -m testbed identify --measurements measurements.csv --scenario NAME --out identified.csv
                               [--robot PATH] [--method iterated|linear] [--sigma-mm MM]
                               [--holdout N | --holdout-by COLUMN | --folds K [--holdout-by COLUMN]]
                               [--holdout-seed S] [--holdout-out residuals.csv]
                               [--model-error-from BLOCK]
                               [--registration-out FILE]
                               [--allow-extra-columns] [--accept-residuals]
                               [--covariance stated|scaled]
                               [--drop-outliers K] [--outlier-threshold T] [--merge-unseen]

The measurements have the plan columns ``q1_deg … qn_deg`` of the robot (optionally ``fx_N …
mz_Nm``), the measured SMR ``x_mm y_mm z_mm`` and optionally ``frame`` (``base`` or ``tracker``,
the same on every row; without it the base frame), as ``python -m testbed measure`` writes them or
as a real tracker's export is converted to. The frame must be the scenario's ``[tracker] frame``.

The output, written atomically, is the identified model (:mod:`testbed.estimator.identified_model_file`):
one row per parameter (``parameter``: estimate, std from Wu et al. eq. 11 with the tracker's σ or
scaled by σ̂, unit, and what it stands for when others merged into it), which covariance the std
use, the merges, the robot, the frame and,
in the tracker frame, the registration found: everything ``python -m testbed predict`` needs.
The registration (the base frame in the tracker frame, as six numbers and as a 4 x 4 transform,
the components that merged into robot parameters named) is printed too, and written atomically as
a transform file (:mod:`testbed.scenario.tracker_transform`: the tracker frame in the base frame,
the inverse) that a scenario's ``[tracker] transform`` reads back: to ``--registration-out``, by
default beside ``--out`` as ``<its stem>-registration.txt`` (``identified-registration.txt``), so
that the placement found is never lost and two identifications in one folder keep their own.

Held-out checks (:mod:`testbed.estimator.holdout`), one kind a run:

- ``--holdout N`` keeps N measurements back, spread evenly through the file (``--holdout-seed
  S``: drawn at random), identifies from the others (the model written is that fit) and prints the
  kept-back residuals (RMS and max distance, per-axis RMS and max, in mm, in the measurements'
  frame). An N that leaves fewer measurements than the parameters need (3 coordinates each), or
  rows that cannot identify them, is refused.
- ``--holdout-by COLUMN`` leaves each block out in turn: COLUMN is a column of the measurement
  file that labels the rows (``sweep``, ``day``), allowed in the file by this option; each block is
  predicted by the fit to the others (leave-one-block-out).
- ``--folds K``: k-fold, every measurement held out once; rows are dealt to the folds in turn (row
  i to fold i mod K, after a shuffle drawn with ``--holdout-seed S`` if given), and with
  ``--holdout-by COLUMN`` block by block, so that every fold holds a share of every block
  (stratified). Folds are not contiguous runs of the file: on sweep data those are whole sweep
  ends, which ``--holdout-by`` asks for by name. 2 ≤ K ≤ the measurements.

With ``--holdout-by`` or ``--folds`` the model written is the fit to every measurement, and the
folds check it. Each check prints, beside the held-out RMS, the RMS the fit predicts for those
rows (the tracker's noise plus the estimate's error at their poses, J Σ Jᵀ from the fit's
covariance; both scaled by σ̂/σ when the covariance is) and the RMS of the normalised errors
(error / predicted std per coordinate; about 1 when the error model holds, with its 95 % χ²
interval); with the covariance scaled and three or more folds fitted, also the same with the
estimate's error inflated by the design effect the other folds' held-out residuals show
(:mod:`testbed.estimator.holdout`: errors the model lacks repeat along a sweep, and a fit that
never saw it errs by more than its covariance says); a fold whose other rows cannot identify
the parameters is named with what they do not see, and left out of the pooled numbers, which say
so. ``--holdout-out`` writes every held-out measurement's residual, predicted std and normalised
error (with its fold).

Each check also measures the model's error at a new pose, τ per coordinate beyond the tracker's
noise and the estimate's error (:mod:`testbed.estimator.model_error`), from its held-out rows of
poses the fit did not see (a k-fold check holds a pose's targets out together, so every row is
one), and ``identified.csv`` records it with its source for ``predict``'s uncertainty.
``--model-error-from BLOCK`` takes it from the held-out rows of that block of ``--holdout-by``
alone: the rows like the poses to be predicted (random poses, where the sweeps, which hold five
axes still, show less of a gear's error), where all rows would mix the kinds.

The solver is Gauss–Newton damped by Levenberg–Marquardt (:mod:`testbed.estimator.gauss_newton`):
the report gives its iterations, final damping, the reason it stopped and the final cost.

Estimates whose residuals the tracker's σ cannot explain are refused
(:mod:`testbed.estimator.plausibility`) unless ``--accept-residuals`` is given; columns other than
those above are refused unless ``--allow-extra-columns`` is given. ``--covariance scaled`` (the
default with ``--accept-residuals``) scales the covariance, and every standard error, by the
residuals' χ²/dof, σ̂ in place of σ (:mod:`testbed.estimator.identification`); ``--covariance
stated`` keeps the tracker's σ. The report and ``identified.csv`` say which was used.

Every measurement's normalised residual (:mod:`testbed.estimator.outliers`) is checked: the rows
above ``--outlier-threshold`` (default 3) are listed with their target; ``--drop-outliers K``
removes up to K of them, the largest first, refitting after each, and lists what it removed.

The scenario's parameters are checked on the measured poses themselves: a parameter they cannot
tell from others (axis sweeps that never turn a joint) is refused, naming what it merges into and
the joints to move, unless ``--merge-unseen`` is given: it is then held at nominal, listed as
merged in the report and in ``identified.csv``, and the kept parameters' ``combination`` says what
they stand for at these poses (:mod:`testbed.estimator.identification`).
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from pathlib import Path

from testbed.cli.common import non_negative_int, positive_int, reports_errors
from testbed.cli.options import add_robot, add_scenario, add_sigma, add_table, scenario_on_robot
from testbed.cli.outputs import check_outputs
from testbed.errors import InputError, PlausibilityWarning


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m testbed identify",
        description="Identify model parameters from SMR measurements with the nominal model.",
    )
    add_robot(parser)
    add_table(parser, "--measurements", "measurements", ", x_mm y_mm z_mm and optionally frame "
              "(base or tracker)")
    add_scenario(parser, "whose parameter set (on the robot) is identified")
    parser.add_argument("--out", required=True, type=Path,
                        help="identified model CSV (parameters, merges, robot, frame, registration)")
    parser.add_argument("--method", default="iterated", choices=("iterated", "linear"),
                        help="Gauss-Newton on the nonlinear model (default) or Wu et al. eq. 10")
    add_sigma(parser, "for the standard errors")
    parser.add_argument("--holdout", type=positive_int, default=None, metavar="N",
                        help="keep N measurements back (spread evenly through the file), identify "
                        "from the rest and report the residuals of the N beside the RMS the fit "
                        "predicts for them")
    parser.add_argument("--holdout-by", default=None, metavar="COLUMN",
                        help="leave each block of rows out in turn: COLUMN of the measurement file "
                        "(allowed in it by naming it here) labels each row's block, such as its "
                        "sweep or day; with --folds, stratify the folds by it instead")
    parser.add_argument("--folds", type=int, default=None, metavar="K",
                        help="k-fold: every measurement held out once, in K folds (rows dealt in "
                        "turn, shuffled with --holdout-seed, stratified by --holdout-by); the "
                        "model written is the fit to all")
    parser.add_argument("--holdout-seed", type=non_negative_int, default=None, metavar="S",
                        help="draw the --holdout N at random, or shuffle the --folds, with this seed")
    parser.add_argument("--holdout-out", type=Path, default=None, metavar="CSV",
                        help="write the held-out measurements' residuals, predicted std and "
                        "normalised errors to this CSV")
    parser.add_argument("--model-error-from", default=None, metavar="BLOCK",
                        help="measure the model error at a new pose, recorded for predict, on the "
                        "held-out rows of this --holdout-by block (the rows like the poses to "
                        "predict; default: every held-out row)")
    parser.add_argument("--registration-out", type=Path, default=None, metavar="FILE",
                        help="the registration found, as a transform file for [tracker] transform "
                        "(default: beside --out, <stem>-registration.txt; tracker frame only)")
    parser.add_argument("--accept-residuals", action="store_true",
                        help="report the estimates even when the residuals are far above sigma "
                        "(a warning instead of an error; for studies of unmodelled errors); the "
                        "covariance is then scaled by the residuals unless --covariance stated")
    parser.add_argument("--covariance", choices=("stated", "scaled"), default=None,
                        help="standard errors from the tracker's sigma (stated; the default) or "
                        "scaled by the residuals' sigma-hat (scaled; the default with "
                        "--accept-residuals)")
    parser.add_argument("--drop-outliers", type=non_negative_int, default=0, metavar="K",
                        help="remove up to K outliers, the largest normalised residual first, "
                        "refitting after each (default 0: list them only)")
    parser.add_argument("--outlier-threshold", type=_threshold, default=None, metavar="T",
                        help="the normalised residual above which a measurement is an outlier "
                        "(default 3)")
    parser.add_argument("--merge-unseen", action="store_true",
                        help="hold the parameters the measured poses cannot tell from others at "
                        "nominal and identify what they see, instead of refusing (the merges "
                        "are reported and written)")
    return parser


@reports_errors
def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)

    from testbed.atomic import write_csv
    from testbed.cli import identification_report as report
    from testbed.estimator.holdout import cross_validate, identify_with_holdout
    from testbed.estimator.identification import identify
    from testbed.estimator.identified_model import IdentifiedModel
    from testbed.estimator.identified_model_file import write_identified_model
    from testbed.estimator.registration import write_registration
    from testbed.pose_set import read_measurements

    scenario = scenario_on_robot(args)
    robot = scenario.robot
    _check_options(args)
    registration_out = _registration_path(args, scenario)
    check_outputs({"--out": args.out, "--holdout-out": args.holdout_out,
                   "--registration-out" if args.registration_out else "the registration file "
                   "(beside --out)": registration_out},
                  {"--measurements": args.measurements})
    options = {"method": args.method, "sigma_mm": args.sigma_mm,
               "allow_extra": args.allow_extra_columns, "accept_residuals": args.accept_residuals,
               "covariance": args.covariance, "drop_outliers": args.drop_outliers,
               "unseen": "merge" if args.merge_unseen else "refuse"}
    if args.outlier_threshold is not None:
        options["outlier_threshold"] = args.outlier_threshold
    holdout = checked = within = None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", PlausibilityWarning)
        if args.holdout is None:
            measurements, folds, within = _folds(args, robot)
            result = identify(measurements, scenario, **options)
            model = IdentifiedModel.of(result, scenario, read_measurements(
                measurements, scenario.robot, args.allow_extra_columns)[0])
            if folds is not None:
                checked = cross_validate(measurements, scenario, folds, **options)
        else:
            result, model, holdout = identify_with_holdout(args.measurements, scenario,
                                                           args.holdout, args.holdout_seed,
                                                           **options)
    model = _with_merges_at_poses(model, result)
    for warning in caught:
        print(f"warning: {warning.message}", file=sys.stderr)
    model = _with_model_error(model, holdout, checked, args, within)
    write_identified_model(args.out, model)
    if args.holdout_out is not None:
        write_csv(args.holdout_out, (holdout or checked).to_frame(robot))
    if model.registration is not None:
        write_registration(registration_out, model.registration)
    lines = (report.fit_lines(result, scenario.name) + report.outlier_lines(result)
             + report.merge_lines(model)
             + report.registration_lines(model)
             + report.holdout_lines(holdout, result, args.holdout_seed)
             + report.cross_validation_lines(checked)
             + _model_error_lines(model, holdout is not None or checked is not None))
    print("\n".join(lines))
    written = [args.out] + [p for p in (args.holdout_out, registration_out) if p is not None]
    print("wrote " + " and ".join(str(p) for p in written))
    return 0


def _with_model_error(model, holdout, checked, args, within=None):
    """The model with the model error at a new pose its held-out check measured
    (:mod:`testbed.estimator.model_error`; on the rows ``within`` of --model-error-from), for
    predict; as it is without a check."""
    import dataclasses

    from testbed.estimator.holdout import model_error_of

    if checked is not None:
        which = "" if within is None else f"{args.holdout_by} = {args.model_error_from}"
        return dataclasses.replace(model, model_error=checked.model_error(within, which))
    if holdout is not None:
        drawn = ("spread evenly" if args.holdout_seed is None
                 else f"drawn with seed {args.holdout_seed}")
        return dataclasses.replace(model, model_error=model_error_of(
            (holdout,), f"--holdout {args.holdout}, {drawn}"))
    return model


def _model_error_lines(model, checked: bool) -> list[str]:
    """What identified.csv records for predict's uncertainty beyond the covariance."""
    error = model.model_error
    if error is None:
        return ["no model error at a new pose recorded for predict: no held-out row holds a pose "
                "its fit did not see (a pose's other targets were fitted); check by folds "
                "(--folds K), which hold a pose's rows out together"] if checked else []
    return [f"model error at a new pose (held-out residuals beyond the tracker's sigma and the "
            f"estimate's error), recorded for predict: {error.std_mm:.5f} mm per coordinate, "
            f"from {error.source}"]


def _with_merges_at_poses(model, result):
    """The identified model with the merges the measured poses made (``--merge-unseen``) listed
    beside the scenario's, and the kept parameters' combinations saying what they stand for
    there."""
    if not result.merged_at_poses:
        return model
    import dataclasses

    stands_for = result.combinations_at_poses
    combinations = tuple(
        label if name not in stands_for
        else f"{stands_for[name]} (at these poses, first order)" if label == name
        else f"{label}; at these poses also {stands_for[name]} (first order)"
        for name, label in zip(model.parameters.names, model.combinations, strict=True))
    merged = tuple(pair for pair in result.merged_at_poses if pair[1])
    unseen = tuple(name for name, into in result.merged_at_poses if not into)
    return dataclasses.replace(model, combinations=combinations, merged=model.merged + merged,
                               unseen=model.unseen + unseen)


def _check_options(args) -> None:
    """Refuse option values and combinations before any work."""
    if args.holdout is not None and args.folds is not None:
        raise InputError(f"--holdout {args.holdout} and --folds {args.folds} are two held-out "
                         f"checks; give one: --holdout N keeps one set of N rows back, --folds K "
                         f"holds every row out once in K folds")
    if args.holdout is not None and args.holdout_by is not None:
        raise InputError(f"--holdout {args.holdout} keeps rows back, --holdout-by "
                         f"{args.holdout_by} leaves whole blocks out; give one (--folds K "
                         f"--holdout-by COLUMN makes folds stratified by the blocks)")
    if args.holdout_out is not None and all(value is None for value in (args.holdout, args.folds,
                                                                        args.holdout_by)):
        raise InputError("--holdout-out needs --holdout N, --holdout-by COLUMN or --folds K: say "
                         "which measurements to hold out")
    if args.model_error_from is not None and args.holdout_by is None:
        raise InputError(f"--model-error-from {args.model_error_from} names a block of "
                         f"--holdout-by COLUMN; give the column that labels the rows' blocks "
                         f"(with --folds K for a k-fold check), or drop the option to measure "
                         f"the model error on every held-out row")
    if args.holdout_seed is not None and args.holdout is None and args.folds is None:
        fix = ("leave-one-block-out draws nothing: drop it, or add --folds K"
               if args.holdout_by is not None else "say which measurements to hold out")
        raise InputError(f"--holdout-seed {args.holdout_seed} needs --holdout N (rows drawn) or "
                         f"--folds K (rows shuffled into folds); {fix}")


def _folds(args, robot):
    """The measurements to identify (a table without the block column, when there is one) and
    the folds that check the fit, or None; refused before any fit (a K out of range, an unknown
    block column)."""
    from testbed.estimator.holdout import Folds, pose_numbers, read_blocks
    from testbed.pose_set import read_measurements

    if args.holdout_by is None and args.folds is None:
        return args.measurements, None, None
    table, blocks = read_blocks(args.measurements, robot, args.holdout_by,
                                args.allow_extra_columns)
    within = None
    if args.model_error_from is not None:
        import numpy as np

        within = np.flatnonzero(blocks == args.model_error_from)
        if not within.size:
            values = ", ".join(dict.fromkeys(blocks))
            raise InputError(f"--model-error-from {args.model_error_from}: no row of "
                             f"{args.measurements} has {args.holdout_by} = "
                             f"{args.model_error_from!r}; name one of its blocks ({values})")
    if args.folds is None:
        return table, Folds.of_blocks(blocks, args.holdout_by), within
    measurements = table if blocks is not None else args.measurements  # a file's errors name it
    poses = pose_numbers(read_measurements(measurements, robot, args.allow_extra_columns)[0])
    folds = Folds.k_fold(len(table), args.folds, args.holdout_seed, blocks, args.holdout_by, poses)
    return measurements, folds, within


def _registration_path(args, scenario) -> Path | None:
    """Where the registration found goes: ``--registration-out``, or beside ``--out``; none in
    the base frame (nothing is registered there)."""
    if not scenario.tracker.in_tracker_frame:
        if args.registration_out is not None:
            raise InputError(f"--registration-out {args.registration_out}: the scenario's [tracker] "
                             f"frame is 'base', where no registration is identified; drop the "
                             f"option, or set [tracker] frame = 'tracker' for measurements in the "
                             f"tracker's own frame")
        return None
    if args.registration_out is not None:
        return args.registration_out
    return args.out.with_name(f"{args.out.stem}-registration.txt")
def _threshold(text: str) -> float:
    """argparse ``type``: a finite normalised residual > 0 (argparse names the option)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"the outlier threshold must be a finite normalised "
                                         f"residual > 0, got {text!r}; 3 flags a measurement the "
                                         f"tracker's noise gives with probability 6e-6")
    return value
