"""``python -m testbed.bench planners``: every planner on the geometric scenario, next to the
seed's Tables 1-3 (Matlab, hours to days) — ρ0 min/mean/max over starts/runs/plans, wall time
and evaluations, on 2 worker processes by default.

First, beside its baseline measured in the same run: the batched descent with the analytic
gradient (the ``gradient`` planner's) against the naive alternative, SciPy's L-BFGS-B with
finite-difference gradients, on the same search function (log ρ0² + penalty), from the same
feasible starts, each with a small budget (``--baseline-starts``, ``--baseline-evaluations``).

Options: ``--quick`` (reduced budgets, about a minute), ``--m 3 4 6 12``, ``--workers W``,
``--planners random gradient ...``, ``--seed S``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from testbed.bench.single_core import pin_one_core
from testbed.cli.common import non_negative_int, positive_int
from testbed.wu2013 import (
    WU2013_HYBRID_M12,
    WU2013_M,
    WU2013_PARALLEL_TIME,
    WU2013_RHO0,
    WU2013_TIME,
)

QUICK = {"random": 1_000, "gradient": 200, "genetic": 20, "hybrid": 20, "exchange": 4}
_ORDER = ("random", "gradient", "genetic", "hybrid", "exchange")


def _parser():
    parser = argparse.ArgumentParser(prog="python -m testbed.bench planners")
    parser.add_argument("--quick", action="store_true", help="reduced budgets (about a minute)")
    parser.add_argument("--m", type=positive_int, nargs="+", default=list(WU2013_M))
    parser.add_argument("--workers", type=non_negative_int, default=2)
    parser.add_argument("--planners", nargs="+", default=list(_ORDER), choices=_ORDER)
    parser.add_argument("--seed", type=non_negative_int, default=1)
    parser.add_argument("--baseline-starts", type=non_negative_int, default=2,
                        help="starts of the L-BFGS-B comparison (0: skip it)")
    parser.add_argument("--baseline-evaluations", type=positive_int, default=1500,
                        help="search-function evaluations L-BFGS-B may spend per start")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    pin_one_core()
    from testbed.executors import make_executor
    from testbed.planning.planners import get_planner
    from testbed.planning.problem import PlanningProblem
    from testbed.resolution import resolve
    from testbed.robot.robot_model import KR270_MJCF, load_robot

    geometric = resolve("geometric", load_robot(KR270_MJCF))  # Wu et al.'s robot and scenario
    print(f"criterion + gradient throughput (one core): {_gradient_rate(geometric):,.0f} "
          f"plan evaluations/s for m = 12")
    if args.baseline_starts:
        _against_lbfgsb(geometric, args.baseline_starts, args.baseline_evaluations, args.seed)
    print(f"\ngeometric scenario, {args.workers} worker processes, seed {args.seed}"
          f"{', QUICK budgets' if args.quick else ', the budgets of Wu et al. (2013)'}\n")
    header = (f"{'m':>3} {'planner':<9} {'rho0 min':>9} {'mean':>8} {'max':>8} {'evals':>10} "
              f"{'time':>8} | {'wu2013 min':>8} {'mean':>7} {'max':>7} {'1 core':>7} {'12 core':>7}")
    print(header)
    print("-" * len(header))
    best_known: dict[int, tuple[float, str]] = {}
    hybrid_result: dict[int, tuple[float, float]] = {}
    with make_executor(args.workers) as executor:
        for m in args.m:
            problem = PlanningProblem(geometric, m)
            for name in args.planners:
                planner = get_planner(name)()
                if args.quick:
                    planner = planner.with_budget(QUICK[name])
                plan = planner.plan(problem, args.seed, executor)
                out = plan.outcomes
                if plan.rho0_mm < best_known.get(m, (np.inf, ""))[0]:
                    best_known[m] = (plan.rho0_mm, name)
                if name == "hybrid":
                    hybrid_result[m] = (plan.rho0_mm, plan.wall_time_s)
                print(f"{m:>3} {name:<9} {plan.rho0_mm:>9.5f} {out.get('mean', np.nan):>8.5f} "
                      f"{out.get('max', np.nan):>8.5f} {plan.evaluations:>10,} "
                      f"{plan.wall_time_s:>7.1f}s | {_seed_columns(name, m)}", flush=True)
        if 12 in args.m:
            print("\nreduction of problem dimension (Wu et al. Table 4), m = 12 = m0 x k, hybrid for m0:")
            from testbed.planning.planners import factorization_table

            inner = get_planner("hybrid")()
            if args.quick:
                inner = inner.with_budget(QUICK["hybrid"])
            table = factorization_table(PlanningProblem(geometric, 12), inner, args.seed, executor)
            print(table.to_string(index=False, float_format=lambda v: f"{v:.5f}"))
            for row in table.itertuples():  # a repeated plan is a 12-experiment plan too
                if row.rho0_mm < best_known.get(12, (np.inf, ""))[0]:
                    best_known[12] = (row.rho0_mm, f"hybrid {row.m0}x{row.k}")
    print()
    for m, (rho0, wall) in hybrid_result.items():
        best, who = best_known[m]
        print(f"hybrid m = {m}: rho0 {rho0:.5f} mm in {wall:.1f} s, {100 * (rho0 / best - 1):+.2f} % "
              f"from the best of this run ({best:.5f} mm, {who})"
              + (f"; Wu et al.: {WU2013_HYBRID_M12}" if m == 12 else ""))
    return 0


def _seed_columns(name: str, m: int) -> str:
    if m not in WU2013_M or name not in WU2013_RHO0:
        return ""
    i = WU2013_M.index(m)
    lo, mean, hi = WU2013_RHO0[name][i]
    parallel = WU2013_PARALLEL_TIME.get(name, ("-",) * 4)[i]
    return f"{lo:>8.4f} {mean:>7.4f} {hi:>7.4f} {WU2013_TIME[name][i]:>7} {parallel:>7}"


def _gradient_rate(scenario, m: int = 12, plans: int = 2000) -> float:
    from testbed.planning.objective import Objective
    from testbed.planning.problem import PlanningProblem

    problem = PlanningProblem(scenario, m)
    objective = Objective(problem)
    q, force = problem.sample_experiments(np.random.default_rng(0), plans * m)
    q, force = q.reshape(plans, m, 6), force.reshape(plans, m)
    objective.search_terms(q[:10], force[:10], 1.0)  # warm up
    start = time.perf_counter()
    objective.search_terms(q, force, 1.0)
    return plans / (time.perf_counter() - start)


def _against_lbfgsb(scenario, starts: int, evaluations: int, seed: int, m: int = 12) -> None:
    """Print the descent beside SciPy's L-BFGS-B with finite differences (module docstring)."""
    from scipy.optimize import minimize

    from testbed.bench.side_by_side import Table, load_average
    from testbed.planning.objective import Objective
    from testbed.planning.planners.multistart_gradient import Descent, descend
    from testbed.planning.problem import PlanningProblem

    problem = PlanningProblem(scenario, m)
    objective = Objective(problem)
    q0, force0 = problem.sample_experiments(np.random.default_rng(seed), starts * m)
    q0, force0 = q0.reshape(starts, m, -1), force0.reshape(starts, m)
    descent = Descent()
    start = time.process_time()
    _, _, ours, _ = descend(problem, q0, force0, descent)
    ours_s = time.process_time() - start
    lower, upper = problem.joint_bounds_rad
    bounds = list(zip(np.tile(lower, m), np.tile(upper, m), strict=True))
    weight = descent.penalty_end  # a fixed penalty: the naive use of a library minimiser
    theirs, spent = [], 0
    start = time.process_time()
    for q, force in zip(q0, force0, strict=True):
        def search(x, force=force):
            return float(objective.search_terms(x.reshape(1, m, -1), force[None], weight)[0][0])

        found = minimize(search, q.ravel(), method="L-BFGS-B", bounds=bounds,
                         options={"maxfun": evaluations})
        spent += found.nfev
        plan = np.clip(found.x.reshape(1, m, -1), lower, upper)
        *_, rho2, feasible = objective.search_terms(plan, force[None], weight)
        theirs.append(np.sqrt(rho2[0]) if feasible[0] else np.inf)
    theirs_s = time.process_time() - start
    theirs = np.asarray(theirs)
    print(f"\nthe analytic batched descent ({descent.iterations} steps) against SciPy L-BFGS-B with "
          f"finite differences (at most {evaluations:,} evaluations), geometric, m = {m}, the same "
          f"{starts} feasible starts, one core, CPU time; {load_average()}")
    table = Table("L-BFGS-B")
    table.row("time per start", "s", ours_s / starts, theirs_s / starts, higher_is_better=False)
    table.row("evaluations per start (ours each with its analytic gradient)", "",
              descent.iterations + 1, spent / starts, higher_is_better=False)
    table.row("best rho0 over the starts (feasible plans only)", "mm", float(ours.min()),
              float(theirs.min()), higher_is_better=False, digits="{:.5f}")
    table.row("mean rho0 over the starts", "mm", float(ours.mean()), float(theirs.mean()),
              higher_is_better=False, digits="{:.5f}")
    table.note(f"L-BFGS-B ended infeasible (outside C3/C4) in {int(np.isinf(theirs).sum())} of "
               f"{starts} starts")
