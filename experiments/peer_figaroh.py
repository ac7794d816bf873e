"""Beyond the paper: the best-known open peer, side by side. FIGAROH 1.0.2's base parameters and
D-optimal calibration designs against the testbed's minimal set and its hybrid ρ0 planner.

On every robot of ``assets/`` (FIGAROH reads the MJCF through ``pinocchio.buildModelFromMJCF``;
:mod:`experiments.figaroh_calls` says what is FIGAROH's code and what is ours):

- **Base parameters**: FIGAROH's count of the geometric parameters with the base frame and the
  tip unknown (position measured), its QR's merges, the six names it renames ``base_*`` and the
  joint parameters its absorbed-parameter check then drops, beside the testbed's minimal set of
  the same question (``placements+offsets+smr+base_frame``,
  :func:`testbed.estimator.minimal_set.minimal_of`) and its merges.
- **Plans**: one pool of ``POOL`` feasible candidates of the ``geometric`` scenario, drawn by the
  scenario's own sampler (``PlanningProblem.sample_experiments``, which also seeds the hybrid's
  GA), from which FIGAROH's SOCP (its m heaviest weights) and its Detmax choose plans of
  m = 12 and 24 and of FIGAROH's own automatic counts (its weight threshold and its IROC
  plateau); the hybrid plans the same m over the whole feasible space at its default budget.
  At the threshold count (the relaxation's support, which grows with the pool: about 80 of 400
  candidates) only the SOCP's own selection is judged: the searches' time grows with m (FIGAROH's
  Detmax evaluates its criterion in Python, pose by pose). Every plan is judged alike: its ρ0
  recomputed by the testbed and its Monte-Carlo error at the test pose against one drawn truth
  per robot, with its 95 % interval. Each planner runs in a process of its own on one core:
  its wall and CPU time, and that process's peak resident memory (``ru_maxrss``) beside its peak
  before planning (imports, robot and pool). With ``--workers`` W > 1 (0 = every core), W
  robots are planned at a time, so each planner shares the cores with the others' (as it does
  with any other work on the machine).

FIGAROH is optional: without it the experiment is skipped, and says how to install it.
``--quick`` plans on the KR 270 alone, from a pool of ``QUICK_POOL``, at m = 12 and the IROC count.

Writes ``peer_figaroh_parameters`` and ``peer_figaroh_plans`` (CSV + Markdown).
"""

from __future__ import annotations

import math
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pandas as pd

from experiments.common import draw_truth, entry_point, monte_carlo, write_table
from testbed.errors import InputError

SCENARIO = "geometric"
ROBOTS = ("kuka_kr270/kr270.xml", "kuka_iiwa_14/iiwa14.xml", "universal_robots_ur5e/ur5e.xml",
          "fanuc_r2000ic_165f/r2000ic_165f.xml")
POOL = 400  # SOCP on 400 candidates peaks near 1.1 GB on the KR 270 (600: 2.1 GB, 2,000: 21 GB)
QUICK_POOL = 60
M = (12, 24)
QUICK_M = (12,)
# the m of the searches (Detmax, the hybrid): the fixed ones and FIGAROH's IROC count; at its
# threshold count (the relaxation's support, ~80 poses of 400) only the SOCP's own selection
SEARCHED_COUNTS = ("fixed", "iroc")
PLANNERS = ("hybrid", "figaroh socp", "figaroh detmax")


class PeerMissing(InputError):
    """FIGAROH (the optional peer) does not import; the message says how to install it."""


def unavailable() -> str | None:
    """Why the experiment cannot run here (FIGAROH or its solvers do not import, and how to
    install them), or None; ``python -m experiments`` skips it with that message."""
    from experiments.figaroh_calls import figaroh_missing

    return figaroh_missing()


def run(options) -> list[str]:
    missing = unavailable()
    if missing is not None:
        raise PeerMissing(f"{missing}; nothing was written")
    robots = ROBOTS[:1] if options.quick else ROBOTS
    # robots side by side on ``--workers`` (their planners run in processes of their own; the
    # threads wait on those and judge the plans), the table in the order of ROBOTS
    workers = min(options.workers or os.cpu_count() or 1, len(robots))
    with ThreadPoolExecutor(workers) as threads:
        done = list(threads.map(lambda path: _robot(path, options), robots))
    parameters = [row for row, _ in done]
    plans = [row for _, rows in done for row in rows]
    return (write_table(options.out, "peer_figaroh_parameters", pd.DataFrame(parameters),
                        "FIGAROH's base parameters beside the testbed's (base frame and tip "
                        "unknown, position measured)")
            + write_table(options.out, "peer_figaroh_plans", _against_hybrid(pd.DataFrame(plans)),
                          "FIGAROH's D-optimal designs beside the hybrid's ρ0 plans, judged at "
                          "the test pose (geometric scenario)"))


def _robot(path: str, options) -> tuple[dict, list[dict]]:
    """The base-parameter row and the plan rows of one robot file of ``assets/``."""
    from testbed.planning.problem import PlanningProblem
    from testbed.resolution import resolve
    from testbed.robot.robot_model import ASSETS_DIR, load_robot

    mjcf = ASSETS_DIR / path
    robot = load_robot(mjcf)
    scenario = resolve(SCENARIO, robot)
    problem = PlanningProblem(scenario, M[0])
    size = QUICK_POOL if options.quick else POOL
    pool, _ = problem.sample_experiments(np.random.default_rng(options.planner_seed), size)
    parameters_row = _parameters_row(robot, scenario, pool)
    print(f"  {robot.mjcf_path.name}: base parameters FIGAROH {parameters_row['figaroh_count']}, "
          f"testbed {parameters_row['testbed_count']}", flush=True)
    task = {"mjcf": str(mjcf), "tool_frame": robot.targets[0], "pool_q_rad": pool.tolist(),
            "seed": options.planner_seed, "quick": options.quick, "scenario": SCENARIO}
    socp = _in_own_process(task | {"planner": "socp", "ms": []})
    sizes = _plan_sizes(QUICK_M if options.quick else M, socp["counts"], options.quick)
    searched = [(rule, m) for rule, m in sizes if set(rule.split("+")) & set(SEARCHED_COUNTS)]
    print(f"  {robot.mjcf_path.name}: SOCP on {size} candidates {socp['wall_time_s']:.1f} s; "
          f"FIGAROH's counts {socp['counts']}", flush=True)
    detmax = _in_own_process(task | {"planner": "detmax", "ms": [m for _, m in searched]})
    hybrid = _in_own_process(task | {"planner": "hybrid", "ms": [m for _, m in searched]})
    truth = draw_truth(scenario, options.seed)
    rows = []
    detmax_runs = {run["m"]: run | {"baseline_rss_mb": detmax["baseline_rss_mb"]}
                   for run in detmax["runs"]}
    for rule, m in sizes:
        plans = {"figaroh socp": (socp["ranked"][:m], socp)}
        if m in detmax_runs:
            plans["figaroh detmax"] = (detmax_runs[m]["chosen"], detmax_runs[m])
        for name, (chosen, timing) in plans.items():
            rows.append(_plan_row(robot, scenario, truth, options, rule, m, name, pool[chosen],
                                  timing, size, len(set(chosen))))
    for (rule, m), run in zip(searched, hybrid["runs"], strict=True):
        rows.append(_plan_row(robot, scenario, truth, options, rule, m, "hybrid",
                              np.asarray(run["q_rad"]), run | {"baseline_rss_mb":
                                                               hybrid["baseline_rss_mb"]},
                              size, m))
    return parameters_row, rows


def _plan_sizes(fixed, counts: dict, quick: bool) -> list[tuple[str, int]]:
    """``(rule, m)`` of every plan size, each m once (``"fixed+iroc"`` where FIGAROH's count is
    a fixed one); at ``quick`` without the threshold count."""
    rules: dict[int, list[str]] = {m: ["fixed"] for m in fixed}
    for rule, m in counts.items():
        if not (quick and rule == "threshold"):
            rules.setdefault(int(m), []).append(rule)
    return [("+".join(r), m) for m, r in rules.items()]


def _parameters_row(robot, scenario, pool: np.ndarray) -> dict:
    """FIGAROH's base parameters of the robot beside the testbed's minimal set of the same
    question (the geometric parameters, base frame and SMR unknown, position only)."""
    from experiments.figaroh_calls import FigarohRobot, base_parameters, figaroh_version
    from testbed.estimator.minimal_set import candidates, minimal_of

    ours = minimal_of(robot, robot.parameter_set(candidates(True, False, True)))
    theirs = base_parameters(FigarohRobot.of(robot.mjcf_path, robot.targets[0], len(pool)), pool)
    return {
        "robot": robot.mjcf_path.name, "joints": robot.n_joints,
        "testbed_count": len(ours.identifiable), "figaroh_count": theirs["count"],
        "agree": len(ours.identifiable) == theirs["count"],
        "figaroh_count_base_prepended": theirs["count_base_prepended"],
        "figaroh_joint_base": len(theirs["joint_base"]),
        "figaroh_renamed_base": ", ".join(theirs["renamed_away"]),
        "figaroh_absorbed": ", ".join(theirs["absorbed"]),
        "figaroh_merges": "; ".join(e for e in theirs["joint_expressions"] if any(
            sign in e for sign in ("+", "-"))),
        "testbed_merges": "; ".join(ours.merges),
        "scenario_parameters": len(scenario.parameters), "figaroh_version": figaroh_version(),
    }


def _plan_row(robot, scenario, truth, options, rule: str, m: int, planner: str,
              q_rad: np.ndarray, timing: dict, pool: int, distinct: int) -> dict:
    """One plan judged by the testbed: ρ0 at the test pose, and its Monte-Carlo error there."""
    from testbed.planning.objective import Objective
    from testbed.planning.problem import PlanningProblem
    from testbed.pose_set import PoseSet

    problem = PlanningProblem(scenario, m)
    experiments = PoseSet.unloaded(q_rad).each_target(problem.target_indices)
    rho0 = float(Objective(problem).rho0_mm(q_rad[None])[0])
    row = {"robot": robot.mjcf_path.name, "m_rule": rule, "m": m, "planner": planner,
           "pool": pool if planner != "hybrid" else math.nan, "distinct_poses": distinct,
           "rho0_mm": rho0, **monte_carlo(experiments, scenario, truth, options),
           "wall_time_s": timing["wall_time_s"], "cpu_time_s": timing["cpu_time_s"],
           "peak_rss_mb": timing["peak_rss_mb"], "baseline_rss_mb": timing["baseline_rss_mb"]}
    print(f"  {row['robot']:<18} m = {m:3d} ({rule:<9}) {planner:<15} rho0 {rho0:.5f} mm, MC "
          f"{row['mc_rho0_mm']:.5f} mm, {row['wall_time_s']:6.1f} s, {row['peak_rss_mb']:6.0f} MB",
          flush=True)
    return row


def _in_own_process(task: dict) -> dict:
    """A planner's runs in a fresh process (spawned: nothing inherited), for its own peak memory."""
    from experiments.figaroh_calls import run_planner

    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as process:
        return process.submit(run_planner, task).result()


def _against_hybrid(frame: pd.DataFrame) -> pd.DataFrame:
    """``mc_inside`` (the plan's ρ0 inside its Monte-Carlo interval) and ``mc_vs_hybrid`` (its
    Monte-Carlo error over the hybrid's of the same robot and m, - 1; NaN where the hybrid did
    not plan that m)."""
    frame = frame.copy()
    frame["mc_inside"] = (frame.mc_ci_low_mm <= frame.rho0_mm) & (frame.rho0_mm <= frame.mc_ci_high_mm)
    hybrid = frame[frame.planner == "hybrid"].set_index(["robot", "m"])["mc_rho0_mm"]
    reference = [hybrid.get((r, m), math.nan) for r, m in zip(frame.robot, frame.m, strict=True)]
    frame["mc_vs_hybrid"] = frame.mc_rho0_mm / np.asarray(reference, dtype=float) - 1.0
    return frame


main = entry_point("peer_figaroh", __doc__, run)

if __name__ == "__main__":
    raise SystemExit(main())
