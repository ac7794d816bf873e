"""``python -m testbed check``: whether every pose of a plan keeps the robot's collision model and the
work cell's constraints C5-C7.

    python -m testbed check --plan plan.csv --scenario geometric [--robot PATH]
    python -m testbed check --plan plan.csv --scenario cell [--robot PATH]
    python -m testbed check --plan plan.csv --config campaign.toml

In a scenario without a cell, prints per pose the margin of the robot's own collision model: its
links that are not adjacent, and the floor, at least the 20 mm clearance apart
(:mod:`testbed.cell.robot_collisions`). In a scenario with a cell, the margins of C5 (collisions:
robot with the cell, links with each other and the floor, with the cell's clearance), C6 (the
beam's line of sight from the tracker head to the SMR) and C7 (the beam within the SMR's acceptance
half-angle, and the tracker's elevation range where the scenario gives one). Then why each failing
pose fails, and notes on poses off the controller's resolution and poses held twice (what the
planners never write). Any plan in the plan's column format is checked, including one made
elsewhere; the poses are checked as commanded (the loads, which deflect the arm by millimetres,
are not applied). The cell is the scenario's (``--scenario``, e.g. ``cell``) or a campaign
configuration's ``[cell]`` and ``[tracker]`` (``--config``).

In a cell, a second table gives each pose's margins against the cell as it will be on the day
(docs/cell.md, "Margins"): the pose where the arm will stand, sagged as the model predicts under
the plan's load and the arm's weight, each constraint's nominal margin there, the standard
deviation σ of its value from the scenario's ``[truth]`` spreads, and the probability Φ(m/σ) that
the real cell keeps it; and the probability that the pose keeps all of them (a lower bound),
against ``[cell] keep_probability``.

Exit status 0 when every pose keeps the constraints (in a cell, with ``keep_probability`` too), 1
when one does not (see :mod:`testbed.cli.common`).
"""

from __future__ import annotations

import argparse

import numpy as np

from testbed.cli.common import CHECK_FAILED, reports_errors
from testbed.cli.options import add_robot, add_scenario, add_table, scenario_on_robot


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m testbed check",
                                     description=__doc__.split("\n")[0].split(": ", 1)[1])
    add_robot(parser)
    add_table(parser, "--plan", "checks")
    add_scenario(parser, "whose collision clearance, or work cell (cell) and C5-C7, are checked")
    return parser


@reports_errors
def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from testbed.pose_set import PoseSet

    scenario = scenario_on_robot(args)
    robot = scenario.robot
    plan = PoseSet.read_csv(args.plan, robot, allow_extra=args.allow_extra_columns)
    if scenario.cell is None:
        from testbed.cell.robot_collisions import RobotCollisions

        result = RobotCollisions.cached(robot).check(plan.q_rad)
        lines, ok = _collision_lines(result, f"{args.plan}", scenario.name, robot.mjcf_path.name), \
            result.collision_free.all()
        margin_lines = []
    else:
        from testbed.cell import CellChecker, CellModel
        from testbed.planning.feasibility import Feasibility

        with CellChecker(CellModel.of(robot, scenario)) as checker:
            result = checker.check(plan.q_rad)
        lines, ok = _report_lines(result, f"{args.plan}", scenario.name, robot.mjcf_path.name), \
            result.feasible.all()
        margins = Feasibility.of(scenario).cell_margins(plan.q_rad, plan.wrench.force_N, every_pose=True)
        margin_lines = _margin_lines(margins, scenario.truth)
        ok &= margins.kept.all()
    for line in lines + _plan_notes(plan, robot) + margin_lines:
        print(line)
    return 0 if ok else CHECK_FAILED


def _collision_lines(result, plan: str, scenario: str, robot: str) -> list[str]:
    """The robot's collision model, one row per pose, the refusals, and the count."""
    from testbed.cell import REPORT_RANGE_MM

    lines = [f"collision check of {plan}: {len(result)} poses of {robot} in '{scenario}' (no work "
             f"cell: its links that are not adjacent and the floor, clearance "
             f"{result.clearance_mm:g} mm)",
             f"{'pose':>5}  {'collision [mm]':>16}"]
    for i in range(len(result)):
        cell = _cell(result.margin_mm[i], result.collision_free[i], REPORT_RANGE_MM)
        lines.append(f"{i + 1:>5}  {cell:>16}" + ("" if result.collision_free[i] else "   refused"))
    lines += [result.failure(i) for i in np.flatnonzero(~result.collision_free)]
    bad = int((~result.collision_free).sum())
    lines.append(f"{len(result) - bad} of {len(result)} poses keep the robot's collision clearance"
                 + ("" if not bad else f"; {bad} do not"))
    return lines


def _plan_notes(plan, robot) -> list[str]:
    """Notes on poses off the controller's resolution and on poses held twice (not failures:
    a controller takes the nearest step, and a repeated pose may be asked for)."""
    from testbed.planning.repeated_poses import repeated_poses

    notes = []
    rounded = robot.round_to_controller(plan.q_rad)
    off = np.flatnonzero(np.any(np.abs(robot.to_table_units(rounded - plan.q_rad)) > 1e-9, axis=1))
    if len(off):
        notes.append(f"note: {len(off)} of {len(plan)} poses (rows {_rows(off)}) are not multiples of the "
                     f"controller's resolution ({_steps(robot)}): a controller takes the nearest "
                     f"step, and the planners write poses on the steps")
    twice = np.flatnonzero(repeated_poses(rounded))
    if len(twice):
        notes.append(f"note: rows {_rows(twice)} repeat an earlier pose (at the controller's "
                     f"resolution): the planners hold each pose once unless repetition is asked")
    return notes


def _rows(index) -> str:
    return ", ".join(str(i + 1) for i in index)


def _steps(robot) -> str:
    steps = np.unique(robot.controller_resolution_deg)
    return ", ".join(f"{s:g}" for s in steps) + (" deg" if not robot.prismatic.any() else " deg/mm")


def _report_lines(result, plan: str, scenario: str, robot: str) -> list[str]:
    """The table of margins, one row per pose, the refusals, and the count."""
    from testbed.cell import REPORT_RANGE_MM

    elevation = result.elevation_range_deg is not None
    lines = [f"cell check of {plan}: {len(result)} poses of {robot} in the cell of '{scenario}' "
             f"(clearance {result.clearance_mm:g} mm, beam clearance {result.beam_clearance_mm:g} mm, "
             f"SMR half-angle {result.half_angle_deg:g}°)",
             f"{'pose':>5}  {'C5 collision [mm]':>19}  {'C6 line of sight [mm]':>23}  "
             f"{'C7 acceptance [deg]':>21}" + (f"  {'C7 elevation [deg]':>20}" if elevation else "")]
    columns = [(result.collision_margin_mm, result.collision_free, REPORT_RANGE_MM),
               (result.sight_margin_mm, result.in_sight, REPORT_RANGE_MM),
               (result.acceptance_margin_deg, result.acceptance_margin_deg >= 0, None)]
    widths = [19, 23, 21]
    if elevation:
        columns.append((result.elevation_margin_deg, result.elevation_margin_deg >= 0, None))
        widths.append(20)
    for i in range(len(result)):
        cells = [_cell(margin[i], holds[i], cap) for margin, holds, cap in columns]
        lines.append(f"{i + 1:>5}  " + "  ".join(f"{c:>{w}}" for c, w in zip(cells, widths, strict=True))
                     + ("" if result.feasible[i] else "   refused"))
    lines += result.refusals()
    failing = {name: int((~holds).sum()) for name, holds in
               (("C5", result.collision_free), ("C6", result.in_sight), ("C7", result.accepted))}
    bad = int((~result.feasible).sum())
    lines.append(f"{len(result) - bad} of {len(result)} poses keep C5-C7" + (
        "" if not bad else f"; {bad} do not (" + ", ".join(f"{k}: {v}" for k, v in failing.items())
        + ")"))
    return lines


def _cell(margin: float, holds: bool, cap: float | None) -> str:
    """A margin as the table shows it: ``+12.3 ok``, ``-4.0 FAIL``, ``>= +100 ok`` at the cap."""
    value = f">= {cap:+g}" if cap is not None and margin >= cap else f"{margin:+.1f}"
    return f"{value} {'ok' if holds else 'FAIL'}"


def _margin_lines(margins, truth) -> list[str]:
    """Per pose, each constraint's margin where the arm will stand, its σ and the probability the
    real cell keeps it, and the pose's; the poses that fall short of ``keep_probability``."""
    from testbed.cell import REPORT_RANGE_MM

    target = margins.keep_probability
    columns = margins.columns()
    lines = ["", f"margins against the cell on the day: each pose sagged as the model predicts "
             f"(its load, the arm's weight), σ from [truth]: registration "
             f"{truth.registration_std_mm:g} mm / {np.rad2deg(truth.registration_std_rad):g}°, SMR "
             f"{truth.smr_std_mm:g} mm, lengths {truth.length_std_mm:g} mm, offsets "
             f"{np.rad2deg(truth.offset_std_rad):g}°; keep_probability {target:g} "
             f"(margin z = {margins.z:.2f} σ where one constraint binds)",
             f"{'pose':>5}  " + "  ".join(f"{name + ' [' + unit + '] m (σ) P':>31}"
                                          for name, _, _, unit in columns) + f"  {'P(pose)':>8}"]
    probabilities = margins.probabilities()
    for i in range(len(margins)):
        cells = []
        for c, (_, margin, std, unit) in enumerate(columns):
            capped = unit == "mm" and margin[i] >= REPORT_RANGE_MM
            value = f">= {REPORT_RANGE_MM:+g}" if capped else (
                f"{margin[i]:+.1f}" if unit == "mm" else f"{margin[i]:+.2f}")
            cells.append(f"{value} ({std[i]:.{1 if unit == 'mm' else 2}f}) {probabilities[c, i]:.4f}")
        kept = margins.kept[i]
        lines.append(f"{i + 1:>5}  " + "  ".join(f"{cell:>31}" for cell in cells)
                     + f"  {margins.pose_probability[i]:>8.4f}" + ("" if kept else "   short"))
    short = np.flatnonzero(~margins.kept)
    lines.append(f"{len(margins) - len(short)} of {len(margins)} poses keep C5-C7 in the real cell "
                 f"with probability >= {target:g}" + ("" if not len(short) else
                 "; short: " + ", ".join(f"pose {i + 1} ({margins.pose_probability[i]:.3f})"
                                         for i in short)
                 + ": replan in this scenario (the planners keep the margins), or lower "
                   "[cell] keep_probability"))
    return lines
