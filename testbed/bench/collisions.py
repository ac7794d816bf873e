"""``python -m testbed.bench collisions [--n N] [--repeats R]``: the robot's own collision checks per
second, and what they cost the planners' sampler.

For each shipped robot: the check of :mod:`testbed.cell.robot_collisions` (its links that are not
adjacent and the floor, the 20 mm clearance) at N random configurations within the joint limits,
on one core, the best of ``--repeats`` runs, with the share of random poses that keep it; then the
sampler's feasible configurations per second in the geometric scenario (C1-C4, the rounding to the
controller's steps and the collision check, :meth:`Feasibility.sample_configurations`).
"""

from __future__ import annotations

import argparse
import os
import time

from testbed.cli.common import positive_int

_ARMS = ("kuka_kr270/kr270.xml", "kuka_iiwa_14/iiwa14.xml", "universal_robots_ur5e/ur5e.xml",
         "fanuc_r2000ic_165f/r2000ic_165f.xml")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m testbed.bench collisions")
    parser.add_argument("--n", type=positive_int, default=20_000, help="configurations (default 20000)")
    parser.add_argument("--repeats", type=positive_int, default=3)
    args = parser.parse_args(argv)
    from testbed.bench.single_core import pin_one_core

    pin_one_core()
    import numpy as np

    from testbed.cell.robot_collisions import RobotCollisions
    from testbed.planning.problem import PlanningProblem
    from testbed.resolution import resolve
    from testbed.robot.robot_model import ASSETS_DIR, load_robot
    from testbed.scenario import get_scenario

    print(f"the robot's collision checks (links that are not adjacent, the floor; 20 mm), "
          f"N = {args.n:,} random configurations, one core")
    for path in _ARMS:
        robot = load_robot(ASSETS_DIR / path)
        checks = RobotCollisions.cached(robot)
        q = robot.random_configurations(np.random.default_rng(0), args.n)
        checks.collision_free(q[:100])  # warm-up
        best = np.inf
        for _ in range(args.repeats):
            start = time.perf_counter()
            free = checks.collision_free(q)
            best = min(best, time.perf_counter() - start)
        feasibility = PlanningProblem(resolve(get_scenario("geometric"), robot), 12).feasibility
        start = time.perf_counter()
        sampled = feasibility.sample_configurations(np.random.default_rng(1), 2000)
        sampling = time.perf_counter() - start
        print(f"  {robot.mjcf_path.name:<18}{args.n / best:10,.0f} checks/s, {free.mean():6.1%} of "
              f"random poses keep them; sampler {len(sampled) / sampling:8,.0f} feasible poses/s")
    print(f"  load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    return 0
