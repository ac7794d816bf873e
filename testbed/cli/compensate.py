"""``python -m testbed compensate``: the controller angles that put the calibrated robot on targets.

    python -m testbed compensate --identified identified.csv --targets targets.csv
                                 --out commands.csv [--frame base|tracker] [--robot PATH]
                                 [--allow-extra-columns]

The targets, one per row, are either

- target positions ``x_mm y_mm z_mm`` of a target site (``target``, ``smr`` when absent), in the
  frame of the ``frame`` column or ``--frame`` (``base`` or ``tracker`` as ``predict`` offers them;
  default the model's own frame), optionally with the robot's joint columns ``q1_deg … qn_deg``
  (controller angles) as the seed: the configuration to start from (a taught pose, the branch
  meant). Without them the seed is the nominal model's solution from the ``home`` keyframe: the
  least-norm Gauss–Newton path from ``home`` (or, for a target it does not reach, from ``home``
  turned about the first axis towards the target);
- or nominal joint targets, the joint columns alone: the target is where the nominal model (the
  robot file's geometry, rigid, the frame at its nominal placement) puts the site there, and the
  joint target is the seed.

Load columns ``fx_N … mz_Nm`` (base frame, at the target site) are the load the robot carries at
the target: the commands hold the site on the target under it and under the arm's weight, where
the identified model has them (:mod:`testbed.estimator.compensation`). A model without joint
compliances refuses loaded targets, as ``predict`` does. The commands are the configuration
nearest to the seed that reaches the target, within the model's joint box and the controller's
range. In the base frame of a model identified in the tracker's frame, the base's height and turn
about the first axis, which merged into d1 and θ1, stay in those parameters (as in ``predict``):
the base frame is then the identified robot's own, known only up to that part.

The output has a row per target: the compensated controller angles ``q1_deg …`` (empty where the
target is not reached), the loads, ``target``, the target position ``x_mm y_mm z_mm`` and
``frame``, the residual ``residual_x_mm …`` (achieved − target, the identified model's: below
1e-6 mm where reached, the closest the solver came where not), the predicted position uncertainty
at the commands ``std_x_mm std_y_mm std_z_mm radius_95_mm`` (as ``predict`` gives them),
``reachable`` (``yes``/``no``) and ``reason`` (why not). Exit status 0 when every target is
reached, 1 when some are not (listed in the file and on the screen), 2 on malformed input before
any work (an unknown column, a column without its unit, an ``identified.csv`` of another robot
than ``--robot``). The file is written atomically.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

from testbed.cli.common import CHECK_FAILED, reports_errors
from testbed.cli.outputs import check_outputs
from testbed.errors import InputError

_RESIDUAL_COLUMNS = ("residual_x_mm", "residual_y_mm", "residual_z_mm")
_STD_COLUMNS = ("std_x_mm", "std_y_mm", "std_z_mm")
_RADIUS_COLUMN = "radius_95_mm"
_SHOWN = 5  # unreached targets listed on the screen (the file lists all)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m testbed compensate",
        description="The controller angles that put the identified robot's target site on target "
        "positions (or on the nominal model's positions at nominal joint targets), with the arm's "
        "weight and the stated loads; each with its predicted uncertainty.",
    )
    parser.add_argument("--identified", required=True, type=Path,
                        help="the identified model, as python -m testbed identify writes it")
    parser.add_argument("--targets", required=True, type=Path,
                        help="CSV with x_mm,y_mm,z_mm (and optional seed joint columns) or the "
                        "joint columns q1_deg..qn_deg alone; optional target, frame and "
                        "fx_N..mz_Nm load columns")
    parser.add_argument("--frame", choices=("base", "tracker"), default=None,
                        help="the frame of the target positions (default: the targets' frame "
                        "column, else the model's own frame)")
    parser.add_argument("--robot", type=Path, default=None, metavar="PATH",
                        help="the robot's MJCF file, checked to be the one identified.csv names")
    parser.add_argument("--allow-extra-columns", action="store_true",
                        help="ignore columns the targets do not use (default: an unknown column "
                        "is an error)")
    parser.add_argument("--out", required=True, type=Path, help="commands CSV to write")
    return parser


@reports_errors
def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)

    import numpy as np

    from testbed.atomic import write_csv
    from testbed.estimator.compensation import TOLERANCE_MM, JointModel
    from testbed.estimator.identified_model_file import read_identified_model

    check_outputs({"--out": args.out}, {"--identified": args.identified, "--targets": args.targets})
    model = read_identified_model(args.identified)
    robot = model.robot
    _check_robot(args.robot, model, args.identified)
    table, positions, seeded = _read_targets(args.targets, robot, args.allow_extra_columns)
    frame = _frame(table, args.frame, model.frame_name, args.targets)
    joints = JointModel(model, frame)  # refuses a tracker frame the model has not
    model.covariance_matrix  # noqa: B018 - refuses a model without correlations before any work
    seeds = _seeds(table, robot, seeded, args.targets)
    if seeds.is_loaded and not model.parameters.mask("compliance").any():
        raise InputError(f"{args.targets}: the targets are loaded, but {args.identified} has no "
                         f"joint compliance to deflect the robot with: drop the load columns, or "
                         f"identify a loaded scenario (elastostatic, combined, cell)")

    targets_mm = joints.nominal(seeds) if positions is None else positions
    commanded, reached, residual_mm, reasons, iterations = _solve(
        joints, targets_mm, seeds, start_from_home=positions is not None and not seeded)
    out = _commands_table(model, commanded, reached, targets_mm, residual_mm, frame)
    out["reason"] = reasons
    write_csv(args.out, out)

    where = "the robot's base frame" if frame == "base" else "the tracker's frame"
    kind = "nominal joint targets" if positions is None else "target positions"
    seed = ("the joint targets" if positions is None else "the seed columns" if seeded
            else "the nominal model's solution from home")
    weight = "weightless" if model.weight is None else "with the arm's weight as fitted"
    radius = out[_RADIUS_COLUMN].to_numpy()[reached]
    print(f"compensated {reached.sum()} of {len(out)} {kind} in {where} to {TOLERANCE_MM:g} mm "
          f"({weight}; seeds: {seed}; {iterations} Gauss–Newton iterations)"
          + (f", median 95 % radius {np.median(radius):.4g} mm" if reached.any() else "")
          + f"; wrote {args.out}")
    if reached.all():
        return 0
    missed = np.flatnonzero(~reached)
    print(f"{len(missed)} of {len(out)} targets cannot be reached (reachable = no in {args.out}, "
          f"with the reason):", file=sys.stderr)
    for row in missed[:_SHOWN]:
        print(f"  row {row + 1}: {reasons[row]}", file=sys.stderr)
    if len(missed) > _SHOWN:
        print(f"  … and {len(missed) - _SHOWN} more", file=sys.stderr)
    return CHECK_FAILED


def _solve(joints, targets_mm, seeds, start_from_home: bool):
    """The compensated commands of every target: ``(commanded, reached, residual_mm, reasons,
    iterations)``, ``commanded`` the experiments at the solutions (the seeds where not solved),
    the residual achieved − target (the closest the solver came where not reached)."""
    import numpy as np

    from testbed.estimator.compensation import compensate, nominal_from_home
    from testbed.pose_set import PoseSet

    reached, reasons = np.ones(len(seeds), dtype=bool), [""] * len(seeds)
    residual_mm, iterations = np.zeros((len(seeds), 3)), 0
    if start_from_home:
        start = nominal_from_home(joints, targets_mm, seeds)
        reached, reasons, residual_mm = start.reached.copy(), list(start.reasons), start.residual_mm
        seeds, iterations = PoseSet(start.q_rad, seeds.wrench, seeds.target), start.iterations
    q, rows = seeds.q_rad.copy(), np.flatnonzero(reached)  # the targets with a seed
    if rows.size:
        solution = compensate(joints, targets_mm[rows], seeds.rows(rows))
        q[rows], residual_mm[rows], reached[rows] = (solution.q_rad, solution.residual_mm,
                                                     solution.reached)
        for row, reason in zip(rows, solution.reasons, strict=True):
            reasons[row] = reason
        iterations += solution.iterations
    return PoseSet(q, seeds.wrench, seeds.target), reached, residual_mm, reasons, iterations


def _commands_table(model, commanded, reached, targets_mm, residual_mm, frame: str):
    """The output's columns but the reason: the controller angles (empty where not reached), the
    loads, the site, the target, the residual, the uncertainty at the commands, reachable."""
    import numpy as np

    from testbed.estimator.position_uncertainty import PROBABILITY, axis_std_mm, radial_bound_mm
    from testbed.pose_set import FRAME_COLUMN, LOAD_COLUMNS, POSITION_COLUMNS

    robot = model.robot
    out = commanded.to_frame(robot)
    out.loc[~reached, list(robot.joint_columns)] = np.nan
    out = out[[c for c in out.columns if c in robot.joint_columns or c in LOAD_COLUMNS]]
    out["target"] = [robot.targets[t] for t in commanded.targets_measured]
    for column, values in zip(POSITION_COLUMNS, targets_mm.T, strict=True):
        out[column] = values
    out[FRAME_COLUMN] = frame
    for column, values in zip(_RESIDUAL_COLUMNS, residual_mm.T, strict=True):
        out[column] = values
    std, radius = np.full((len(out), 3), np.nan), np.full(len(out), np.nan)
    if reached.any():
        _, covariances = model.predict_with_covariance(commanded.rows(reached), frame)
        std[reached] = axis_std_mm(covariances)
        radius[reached] = radial_bound_mm(covariances, PROBABILITY)
    for column, values in zip(_STD_COLUMNS, std.T, strict=True):
        out[column] = values
    out[_RADIUS_COLUMN] = radius
    out["reachable"] = np.where(reached, "yes", "no")
    return out


def _check_robot(path: Path | None, model, identified: Path) -> None:
    """Refuse a ``--robot`` other than the model file ``identified.csv`` was identified on."""
    if path is None:
        return
    from testbed.estimator.identified_model_file import robot_sha256
    from testbed.robot.robot_model import load_robot

    given = load_robot(path)
    if (given.mjcf_path.resolve() != model.robot.mjcf_path.resolve()
            and robot_sha256(given.mjcf_path) != robot_sha256(model.robot.mjcf_path)):
        raise InputError(f"--robot {path}: {identified} was identified on another robot, "
                         f"{model.robot.mjcf_path}; compensate with the identified model of "
                         f"{given.mjcf_path.name} (identify it from its own measurements), or "
                         f"drop --robot")


def _read_targets(path: Path, robot, allow_extra: bool):
    """The targets table, its positions (m, 3) [mm] or None, and whether it has joint columns.

    Raises:
        InputError: a column without its unit, an unknown column, positions or joint columns in
            part, or neither.
    """
    from testbed.pose_set import POSITION_COLUMNS, measurement_columns
    from testbed.table_io import finite_column, read_table

    columns = measurement_columns(robot)
    _check_units(path, columns)
    table = read_table(path, "targets", columns, allow_extra)
    has = {name: [c for c in group if c in table.columns] for name, group in
           (("positions", POSITION_COLUMNS), ("joints", robot.joint_columns))}
    for name, group in (("positions", POSITION_COLUMNS), ("joints", robot.joint_columns)):
        if has[name] and len(has[name]) < len(group):
            missing = [c for c in group if c not in table.columns]
            what = "target positions" if name == "positions" else "joint columns"
            raise InputError(f"{path}: the {what} need every one of {', '.join(group)}; missing "
                             f"{', '.join(missing)}: add them (or drop the others)")
    if not has["positions"] and not has["joints"]:
        raise InputError(f"{path}: no targets: give target positions {', '.join(POSITION_COLUMNS)} "
                         f"(optionally with seed joint columns) or nominal joint targets "
                         f"{', '.join(robot.joint_columns)}")
    if len(table) == 0:
        raise InputError(f"{path}: no targets (the table has no rows)")
    positions = None
    if has["positions"]:
        import numpy as np

        positions = np.column_stack([finite_column(table, c, str(path)) for c in POSITION_COLUMNS])
    return table, positions, bool(has["joints"])


def _check_units(path: Path, columns) -> None:
    """Refuse a header column that is a known one without its unit (``x`` for ``x_mm``)."""
    try:
        first = path.read_text(encoding="utf-8-sig").splitlines()[:1]
    except (OSError, UnicodeDecodeError):
        return  # read_table says what is wrong with the file
    for name in next(csv.reader(first), []):
        known = [c for c in columns if c.rsplit("_", 1)[0] == name.strip() and c != name]
        if known:
            raise InputError(f"{path}: column {name!r} has no unit; write {known[0]!r} (the "
                             f"units are in the column names: mm, deg, N, Nm)")


def _frame(table, option: str | None, model_frame: str, path: Path) -> str:
    """The targets' frame: the ``frame`` column's, ``--frame`` (they must agree), else the
    model's."""
    from testbed.pose_set import FRAME_COLUMN, measurement_frame

    if FRAME_COLUMN not in table.columns:
        return option or model_frame
    column = measurement_frame(table, str(path))
    if option is not None and option != column:
        raise InputError(f"--frame {option}, but {path}'s frame column says {column!r}; drop one "
                         f"or make them agree")
    return column


def _seeds(table, robot, seeded: bool, path: Path):
    """The seed experiments: the joint columns (checked against the limits) or ``home``, with
    each row's load and target site."""
    from testbed.pose_set import LOAD_COLUMNS, PoseSet

    plan_columns = (*robot.joint_columns, *LOAD_COLUMNS, "target")
    plan = table[[c for c in table.columns if c in plan_columns]].copy()
    if not seeded:
        if "home" not in robot.keyframes:
            raise InputError(f"{path}: target positions without seed joint columns start from "
                             f"the robot's home keyframe, which {robot.mjcf_path.name} does not "
                             f"have; add the joint columns {', '.join(robot.joint_columns)}")
        # placeholders that carry the loads and sites through the checks: the seeds are solved
        home = robot.to_table_units(robot.to_controller(robot.keyframes["home"]))
        for column, value in zip(robot.joint_columns, home, strict=True):
            plan[column] = value
    return PoseSet.from_frame(plan, robot, source=str(path))
