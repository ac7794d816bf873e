"""``python -m testbed.bench margins --plan plan.csv [--truths T] [--seed S]``: whether a plan keeps
C5-C7 in the cells the truth draws, beside the probability its margins promise.

The plan is checked in T drawn truths of the scenario (``--scenario``, default ``cell``, or
``--config``): truth i is the one ``python -m testbed.campaign --seed S+i`` draws, its robot,
SMR and tracker placed in MuJoCo and sagged by its own statics (:mod:`testbed.truth.true_cell`),
independently of the linearisation the margins come from (:mod:`testbed.cell.margins`). Per pose,
the probability the planner's side predicts (:meth:`Feasibility.cell_margins`, a lower bound), and
the share of truths that keep it with its 95 % Clopper-Pearson interval; then the count over all
pose-truths against ``[cell] keep_probability``. The overall interval takes the pose-truths as
independent; a truth's registration moves every pose's beam at once, so the true interval is
somewhat wider.
"""

from __future__ import annotations

import argparse
import os
import time

from testbed.cli.common import non_negative_int, positive_int
from testbed.cli.options import add_robot, add_scenario, add_table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m testbed.bench margins")
    add_robot(parser)
    add_table(parser, "--plan", "checks")
    add_scenario(parser, "whose cell and [truth] spreads the plan is checked in (default cell)")
    parser.add_argument("--truths", type=positive_int, default=1000, help="drawn truths (default 1000)")
    parser.add_argument("--seed", type=non_negative_int, default=0,
                        help="the first truth's seed, the campaign's --seed (default 0)")
    args = parser.parse_args(argv)
    if args.scenario is None and args.config is None:
        args.scenario = "cell"
    import numpy as np

    from testbed.cli.options import scenario_on_robot
    from testbed.errors import InputError
    from testbed.planning.problem import PlanningProblem
    from testbed.pose_set import PoseSet
    from testbed.truth.true_cell import drawn_cell_checks

    scenario = scenario_on_robot(args)
    if scenario.cell is None:
        raise InputError(f"the '{scenario.name}' scenario has no work cell; give --scenario cell or "
                         f"a --config with a [cell] table")
    plan = PoseSet.read_csv(args.plan, scenario.robot, allow_extra=args.allow_extra_columns)
    feasibility = PlanningProblem(scenario, len(plan)).feasibility
    predicted = feasibility.cell_margins(plan.q_rad, plan.wrench.force_N, every_pose=True)
    start = time.perf_counter()
    checks = drawn_cell_checks(plan, scenario, range(args.seed, args.seed + args.truths))
    seconds = time.perf_counter() - start
    failing = np.stack([np.stack([~c.collision_free, ~c.in_sight, ~c.accepted]) for c in checks])
    kept = ~failing.any(axis=1)  # (T, N)
    target = scenario.cell.keep_probability
    print(f"margins: {args.plan}, {len(plan)} poses of {scenario.robot.mjcf_path.name} in the cell "
          f"of '{scenario.name}', {args.truths:,} drawn truths (seeds {args.seed}-"
          f"{args.seed + args.truths - 1}, {seconds:.1f} s); keep_probability {target:g}")
    print(f"{'pose':>5}  {'predicted':>9}  {'kept in truths [95 %]':>28}  {'C5':>5} {'C6':>5} {'C7':>5}")
    for i in range(len(plan)):
        k = int(kept[:, i].sum())
        low, high = _interval(k, args.truths)
        counts = failing[:, :, i].sum(axis=0)
        print(f"{i + 1:>5}  {predicted.pose_probability[i]:>9.4f}  {k / args.truths:>8.4f} "
              f"[{low:.4f}, {high:.4f}]  {counts[0]:>5} {counts[1]:>5} {counts[2]:>5}")
    total, n = int(kept.sum()), kept.size
    low, high = _interval(total, n)
    verdict = "meets" if low >= target or total / n >= target else "falls short of"
    print(f"all: {total:,} of {n:,} pose-truths keep C5-C7 ({total / n:.2%}, 95 % interval "
          f"[{low:.2%}, {high:.2%}]), which {verdict} keep_probability {target:.2%}; failures "
          f"C5 {int(failing[:, 0].sum())}, C6 {int(failing[:, 1].sum())}, C7 "
          f"{int(failing[:, 2].sum())}; predicted mean {predicted.pose_probability.mean():.2%}")
    print(f"  load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    return 0


def _interval(k: int, n: int) -> tuple[float, float]:
    """The 95 % Clopper-Pearson interval of k successes in n trials."""
    from scipy.stats import binomtest

    ci = binomtest(k, n).proportion_ci(0.95, method="exact")
    return float(ci.low), float(ci.high)
