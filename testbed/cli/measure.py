"""``python -m testbed measure``: simulate a laser-tracker campaign of a plan on a drawn robot.

    python -m testbed measure --plan plan.csv --scenario NAME --seed S --out measurements.csv
                              [--robot PATH] [--truth-out truth.json] [--sigma-mm MM] [--gravity]

The plan has the robot's joint columns ``q1_deg … qn_deg`` and optionally ``fx_N fy_N fz_N mx_Nm
my_Nm mz_Nm`` (missing: zero). Every row is checked before anything is simulated (numbers, joint
limits, the robot's rating: 2650 N for the KR 270), and the outputs are written atomically: on any
error no output file is left.

Seeds: the first two of the named streams of :mod:`testbed.seeds` (``SeedSequence(S).spawn(5)``):
the first draws the true robot from the scenario's ``truth`` spec, the second the tracker noise
(through ``LaserTracker.observe``), exactly as ``python -m testbed.campaign --seed S`` does. The
same S gives the same robot and the same measurements bit for bit; a different σ changes the
noise scale, not the robot.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from testbed.cli.common import reports_errors
from testbed.cli.options import add_robot, add_scenario, add_seed, add_sigma, add_table, scenario_on_robot
from testbed.cli.outputs import check_outputs


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m testbed measure",
        description="Simulate laser-tracker measurements of a plan on a perturbed, compliant "
        "robot (the KR 270 unless --robot) in MuJoCo.",
    )
    add_robot(parser)
    add_table(parser, "--plan", "plan")
    add_scenario(parser, "whose truth spec draws the robot")
    add_seed(parser)
    parser.add_argument("--out", required=True, type=Path, help="measurements CSV to write")
    parser.add_argument("--truth-out", type=Path, default=None,
                        help="also write the drawn true robot as JSON (for audit and validation)")
    add_sigma(parser, "per coordinate")
    parser.add_argument("--gravity", action="store_true",
                        help="let the links weigh: every measurement then includes the arm's sag "
                        "under its own estimated masses, an effect the estimator does not model")
    return parser


@reports_errors
def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)

    import numpy as np

    from testbed.atomic import atomic_path
    from testbed.estimator.weighting import describe
    from testbed.pose_set import PoseSet
    from testbed.seeds import streams
    from testbed.truth.laser_tracker import LaserTracker
    from testbed.truth.simulated_robot import SimulatedRobot
    from testbed.truth.true_robot import TrueRobot

    scenario = scenario_on_robot(args)
    robot = scenario.robot
    check_outputs({"--out": args.out, "--truth-out": args.truth_out}, {"--plan": args.plan})
    experiments = PoseSet.read_csv(args.plan, robot, allow_extra=args.allow_extra_columns)

    seeds = streams(args.seed)
    truth_stream = np.random.default_rng(seeds.truth)
    noise_stream = np.random.default_rng(seeds.measurement_noise)
    truth_spec = replace(scenario.truth, gravity=scenario.truth.gravity or args.gravity)
    truth = replace(TrueRobot.draw(truth_stream, truth_spec, robot, scenario.tracker),
                    metadata={"scenario": scenario.name, "seed": args.seed})
    tracker = LaserTracker.for_scenario(scenario, truth.tracker, args.sigma_mm)
    measurements = tracker.measure(SimulatedRobot.with_cell_loads(truth, robot), experiments,
                                   noise_stream)

    with atomic_path(args.out) as tmp_out:
        measurements.to_csv(tmp_out, index=False)
        if args.truth_out is not None:
            truth.write_json(args.truth_out)
    print(f"wrote {len(measurements)} measurements ({describe(tracker.noise)}; {tracker.frame} "
          f"frame) to {args.out}"
          + (f" and the true robot to {args.truth_out}" if args.truth_out else ""))
    return 0
