"""``python -m testbed.bench cell [--n N] [--threads T] [--robot PATH]``: feasibility checks per second.

C5-C7 (:mod:`testbed.cell`) at N random configurations within the joint limits, in the ``cell``
scenario's default cell: on one core (one thread), then in T threads (default: every core; MuJoCo
releases the GIL in its calls, the Python between them does not). Each figure is the best of
``--repeats`` runs. How many of the random poses keep each constraint is printed too: the checks'
cost depends on how near the robot comes to things.
"""

from __future__ import annotations

import argparse
import os
import time

from testbed.cli.common import positive_int


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m testbed.bench cell")
    parser.add_argument("--n", type=positive_int, default=20_000,
                        help="configurations (default 20000)")
    parser.add_argument("--threads", type=positive_int, default=os.cpu_count() or 1,
                        help="threads of the second figure (default: every core)")
    parser.add_argument("--repeats", type=positive_int, default=3)
    parser.add_argument("--robot", default=None, help="MJCF model file (default: the KR 270)")
    args = parser.parse_args(argv)
    from testbed.bench.single_core import pin_one_core

    pin_one_core()
    import numpy as np

    from testbed.cell import CellChecker, CellModel
    from testbed.robot.robot_model import load_robot
    from testbed.scenario import get_scenario

    robot = load_robot(args.robot)
    cell = CellModel.of(robot, get_scenario("cell"))
    q = robot.random_configurations(np.random.default_rng(0), args.n)
    rates = {}
    for threads in dict.fromkeys([1, args.threads]):
        with CellChecker(cell, threads) as checker:
            checker.check(q[:100])  # warm-up
            best, best_cpu = np.inf, np.inf
            for _ in range(args.repeats):
                start, start_cpu = time.perf_counter(), time.process_time()
                result = checker.check(q)
                best = min(best, time.perf_counter() - start)
                best_cpu = min(best_cpu, time.process_time() - start_cpu)
        rates[threads] = args.n / best, args.n / best_cpu
    print(f"cell checks (C5 collisions, C6 line of sight, C7 acceptance), {robot.mjcf_path.name} in "
          f"the default cell, N = {args.n:,} random configurations")
    for threads, (rate, per_cpu) in rates.items():
        label = "one core:" if threads == 1 else f"{threads} threads:"
        target = "   (target >= 20,000)" if threads == 1 else ""
        print(f"  {label:<12}{rate:12,.0f} poses/s{target}; {per_cpu:,.0f} per CPU-second")
    print(f"  load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores: on a busy machine "
          f"the per-CPU-second figure is the one-core rate the checks would have alone")
    print(f"  random poses keeping C5 {result.collision_free.mean():.1%}, C6 "
          f"{result.in_sight.mean():.1%}, C7 {result.accepted.mean():.1%}, all "
          f"{result.feasible.mean():.1%}")
    return 0
