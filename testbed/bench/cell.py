"""``python -m testbed.bench cell [--n N] [--threads T] [--robot PATH]``: feasibility checks per second.

C5-C7 (:mod:`testbed.cell`) in the ``cell`` scenario's default cell, on one core, each figure
beside its baseline timed interleaved with it in the same run (:mod:`testbed.bench.side_by_side`):

- the verdicts alone (:meth:`CellChecker.feasible`, what the planners' sampler asks) against
  ``check(q).feasible``, the checks with every margin that gave them before: at N random
  configurations within the joint limits, and at N candidates as the sampler hands them over
  (C1-C4 held and the wrist aimed at the tracker, :mod:`testbed.planning.feasibility`), where
  most poses reach the collision pass;
- the checks with their margins (:meth:`CellChecker.check`) at the random configurations, on one
  core and in T threads (default: every core; MuJoCo releases the GIL in its calls, the Python
  between them does not), in wall time.

How many of the poses keep each constraint is printed too: the checks' cost depends on how near
the robot comes to things.
"""

from __future__ import annotations

import argparse
import os
import time

from testbed.cli.common import positive_int

_GOAL = ">= 100,000"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m testbed.bench cell")
    parser.add_argument("--n", type=positive_int, default=20_000,
                        help="configurations (default 20000)")
    parser.add_argument("--threads", type=positive_int, default=os.cpu_count() or 1,
                        help="threads of the last figure (default: every core)")
    parser.add_argument("--repeats", type=positive_int, default=3)
    parser.add_argument("--robot", default=None, help="MJCF model file (default: the KR 270)")
    args = parser.parse_args(argv)
    from testbed.bench.single_core import pin_one_core

    pin_one_core()
    import numpy as np

    from testbed.bench.side_by_side import Table, interleaved_best, load_average
    from testbed.cell import CellChecker, CellModel
    from testbed.robot.robot_model import load_robot
    from testbed.scenario import get_scenario

    robot = load_robot(args.robot)
    scenario = get_scenario("cell")
    cell = CellModel.of(robot, scenario)
    random = robot.random_configurations(np.random.default_rng(0), args.n)
    candidates = _candidates(robot, scenario, args.n)
    print(f"cell checks (C5 collisions, C6 line of sight, C7 acceptance), {robot.mjcf_path.name} in "
          f"the default cell; CPU time of this process, best of {args.repeats} interleaved rounds; "
          f"{load_average()}\n")
    table = Table("baseline")
    with CellChecker(cell) as checker:
        for what, q in (("random configurations", random), ("sampler candidates", candidates)):
            if not np.array_equal(checker.feasible(q), checker.check(q).feasible):
                raise AssertionError("the verdicts alone differ from the checks' verdicts")
            verdicts, baseline = interleaved_best(
                [lambda q=q: checker.feasible(q), lambda q=q: checker.check(q).feasible],
                args.repeats)
            table.row(f"C5-C7 verdicts, {len(q):,} {what}, one core", "poses/s",
                      len(q) / verdicts, len(q) / baseline, _GOAL)
        (margins,) = interleaved_best([lambda: checker.check(random)], args.repeats)
        result = checker.check(random)
    table.row(f"C5-C7 with their margins, {args.n:,} random configurations, one core", "poses/s",
              args.n / margins, None, _GOAL)
    table.note("baseline: check(q).feasible, the checks with every margin, which the sampler asked")
    if args.threads > 1:
        with CellChecker(cell, args.threads) as checker:
            checker.check(random[:100])  # warm-up
            wall = np.inf
            for _ in range(args.repeats):
                start = time.perf_counter()
                checker.check(random)
                wall = min(wall, time.perf_counter() - start)
        table.row(f"C5-C7 with their margins, {args.threads} threads, wall time", "poses/s",
                  args.n / wall, args.n / margins)
        table.note("baseline: one core's CPU time; on a busy machine threads wait for cores")
    table.note(f"random poses keeping C5 {result.collision_free.mean():.1%}, C6 "
               f"{result.in_sight.mean():.1%}, C7 {result.accepted.mean():.1%}, all "
               f"{result.feasible.mean():.1%}")
    return 0


def _candidates(robot, scenario, n: int):
    """``n`` configurations as the sampler checks them in the cell: uniform, the wrist aimed,
    rounded to the controller, C1-C4 held (and C7's screen in the chain)."""
    import numpy as np

    from testbed.planning.aiming import aim_wrist
    from testbed.planning.problem import PlanningProblem
    from testbed.resolution import resolve

    feasibility = PlanningProblem(resolve(scenario, robot), 12).feasibility
    rng = np.random.default_rng(1)
    found, count = [], 0
    while count < n:
        q = aim_wrist(feasibility.chain, robot.random_configurations(rng, 4 * n), feasibility.tracker,
                      None, (robot.lower_rad, robot.upper_rad), rng)
        q = robot.round_to_controller(q)
        found.append(q[np.all(feasibility.constraint_values(q) <= 0, axis=-1)])
        count += len(found[-1])
    return np.concatenate(found)[:n]
