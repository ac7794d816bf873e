"""``python -m testbed export-program``: a plan as a robot program, its poses as a measuring tour.

    python -m testbed export-program --plan plan.csv --format krl --out program/
    python -m testbed export-program --plan plan.csv --format csv --out program/ \\
        --robot assets/fanuc_r2000ic_165f/r2000ic_165f.xml --scenario cell

Orders the plan's poses to shorten the measuring time (synchronous PTP time at the axes' speed
limits of the model file, from ``home`` back to ``home``; exact up to 13 distinct poses, else a
heuristic with its distance from a lower bound), checks every move in the work cell along its path
and adds via points where a straight move is not free (``testbed/program/``), then writes into
``--out``:

- ``<name>.csv``, always: the neutral sequence, one row per point, in the controller's angles;
- ``<name>.src`` and ``<name>.dat`` with ``--format krl``: a KUKA KRL module (exact-stop PTP moves,
  one E6AXIS per point, the velocity and settling time as settings in the .dat, a handshake with the
  tracker per pose, HALT where a load is hung). Only a robot whose model file states maker KUKA
  and controller language KRL (the KR 270) takes it; the others get the CSV.

The cell is the scenario's (``--scenario``, default ``cell``) or a campaign configuration's
(``--config``); a scenario without one (``geometric``, ``combined``, ...) checks the tour against
the robot alone on its floor, its links and the floor, with no beam to keep
(:func:`testbed.program.measuring_tour.tour_cell`, as a campaign's export does). Prints the
tour's order, its time and the files. Exit status 0, or 2 for a refusal: a format the robot
cannot take, a pose the cell forbids, a move no via point frees (see :mod:`testbed.cli.common`).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from testbed.cli.common import reports_errors
from testbed.cli.options import add_robot, add_scenario, add_table, scenario_on_robot
from testbed.cli.outputs import check_outputs
from testbed.errors import InputError

_DEFAULT_SCENARIO = "cell"  # the tour is checked in a work cell


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m testbed export-program",
                                     description=__doc__.split("\n")[0].split(": ", 1)[1])
    add_robot(parser)
    add_table(parser, "--plan", "program")
    add_scenario(parser, f"whose work cell the moves are checked in (default {_DEFAULT_SCENARIO})")
    parser.set_defaults(scenario_default=_DEFAULT_SCENARIO)
    parser.add_argument("--format", required=True, choices=("krl", "csv"),
                        help="krl: a KUKA KRL module and the CSV; csv: the neutral CSV only")
    parser.add_argument("--out", required=True, type=Path, metavar="DIR",
                        help="folder the files are written to (created if missing)")
    parser.add_argument("--name", default="CALIB_TOUR",
                        help="the program's name (KRL: at most 24 letters, digits and _; the "
                             "files are <name>.src/.dat/.csv in lower case)")
    parser.add_argument("--velocity-percent", type=float, default=100.0,
                        help="PTP velocity, percent of the axes' speed limits (default 100)")
    parser.add_argument("--settle-s", type=float, default=2.0,
                        help="wait at each pose before the reading [s] (default 2)")
    parser.add_argument("--measure-s", type=float, default=1.0,
                        help="the tracker's reading time per pose, for the time estimate [s] "
                             "(default 1)")
    parser.add_argument("--sample-step-deg", type=float, default=0.25,
                        help="largest axis change between checked samples of a move [deg] "
                             "(default 0.25)")
    parser.add_argument("--keep-beam", action="store_true",
                        help="the beam (line of sight, acceptance) must hold during the moves too")
    parser.add_argument("--reading-output", type=int, default=1,
                        help="KRL: the output that asks the tracker for a reading (default 1)")
    parser.add_argument("--reading-input", type=int, default=1,
                        help="KRL: the input the tracker sets when the reading is done (default 1)")
    return parser


@reports_errors
def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from testbed.pose_set import PoseSet
    from testbed.program import ProgramSettings, plan_tour
    from testbed.program.krl import check_program_name, require_krl, write_krl
    from testbed.program.measuring_tour import tour_cell
    from testbed.program.neutral_csv import write_program_csv
    from testbed.program.travel_time import axis_speeds_rad_s

    settings = ProgramSettings(args.velocity_percent, args.settle_s, args.measure_s,
                               args.sample_step_deg, args.keep_beam, args.reading_output,
                               args.reading_input)
    scenario = scenario_on_robot(args)
    robot = scenario.robot
    if args.keep_beam and scenario.cell is None:
        raise InputError(f"--keep-beam: scenario '{scenario.name}' has no tracker in a "
                         f"work cell whose beam the moves could keep; drop --keep-beam, or give "
                         f"a scenario with a [cell] (--scenario cell)")
    name = check_program_name(args.name)
    if args.format == "krl":
        require_krl(robot)
    axis_speeds_rad_s(robot, settings.velocity_percent)  # refuses a file without speeds, first
    stem = name.lower()
    outputs = {"--out (CSV)": args.out / f"{stem}.csv"}
    if args.format == "krl":
        outputs |= {"--out (.src)": args.out / f"{stem}.src", "--out (.dat)": args.out / f"{stem}.dat"}
    check_outputs(outputs, {"--plan": args.plan})
    cell = tour_cell(scenario)
    plan = PoseSet.read_csv(args.plan, robot, allow_extra=args.allow_extra_columns)
    tour = plan_tour(plan, cell, settings, beam=scenario.cell is not None)
    written = [write_program_csv(tour, robot, outputs["--out (CSV)"])]
    if args.format == "krl":
        written += write_krl(tour, robot, args.out, name, str(args.plan))
    print(tour.summary())
    print("order (plan rows): " + " ".join(map(str, tour.plan_rows)))
    for path in written:
        print(f"wrote {path}")
    return 0
