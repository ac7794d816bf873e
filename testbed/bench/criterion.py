"""``python -m testbed.bench criterion``: ρ0 evaluations per second and a 1,000-trial validation,
each beside its baseline measured in the same run.

1. ρ0 (Wu et al. eq. 14) of random ``paper9`` plans of m = 12 experiments at the test pose, on one
   core, batched: the chain's forward kinematics, B for every plan pose and the criterion, in
   chunks of a few thousand configurations (cache-sized); then the criterion alone on the same B.
2. The weighted ρ0 of random feasible ``cell`` plans: 22 parameters, every measurement whitened by
   its range-dependent covariance (docs/cell.md), through the planners' own objective; then the
   criterion alone on the same B.
3. The time of a 1,000-trial Monte-Carlo validation of a 12-experiment ``combined`` plan and of a
   ``cell`` plan (seeded feasible random plans), without the one-off MuJoCo simulation of the
   truth.

The baseline of parts 1 and 2 is the same pipeline with the criterion's reference form
(:mod:`testbed.criteria.rho0_reference`, the factor-then-solve ρ0 the optimised one replaced),
timed interleaved with it (:mod:`testbed.bench.side_by_side`); the two must agree to 1e-12. The
Monte-Carlo keeps no second implementation: its row has no baseline.
"""

from __future__ import annotations

import argparse

from testbed.cli.common import non_negative_int, positive_int

M = 12  # experiments per plan, as in Wu et al.'s Tables 1-3
_AGREEMENT = 1e-12  # largest relative difference accepted between the criterion and its reference


def main(argv: list[str] | None = None) -> int:
    from testbed.bench.single_core import pin_one_core

    pin_one_core()
    parser = argparse.ArgumentParser(prog="python -m testbed.bench criterion")
    parser.add_argument("--plans", type=positive_int, default=20_000, help="plans for the rho0 rate")
    parser.add_argument("--cell-plans", type=positive_int, default=5_000,
                        help="plans for the weighted rho0 rate (drawn feasible, which is slow)")
    parser.add_argument("--chunk", type=positive_int, default=4096, help="configurations per numpy pass")
    parser.add_argument("--trials", type=positive_int, default=1000, help="Monte-Carlo trials")
    parser.add_argument("--repeats", type=positive_int, default=5,
                        help="interleaved timing rounds; each figure is the best")
    parser.add_argument("--seed", type=non_negative_int, default=0)
    args = parser.parse_args(argv)

    from testbed.bench.side_by_side import Table, load_average
    from testbed.robot.robot_model import KR270_MJCF, load_robot

    robot = load_robot(KR270_MJCF)
    print(f"bench criterion: one core (BLAS pinned), seed {args.seed}; {load_average()}")
    print(f"CPU time of this process, best of {args.repeats} rounds, each figure interleaved with "
          f"its baseline (the same pipeline with the reference rho0)\n")
    table = Table("baseline")
    _rho0_rate(table, robot, args)
    _weighted_rho0_rate(table, robot, args)
    for scenario in ("combined", "cell"):
        _monte_carlo_time(table, robot, args.trials, args.seed, scenario)
    print(f"\nat the end: {load_average()}")
    return 0


def _chunked(function, plans: int, per_chunk: int):
    """A function of the whole batch that applies ``function(slice)`` chunk by chunk."""
    import numpy as np

    def run():
        out = np.empty(plans)
        for s in range(0, plans, per_chunk):
            out[s : s + per_chunk] = function(slice(s, s + per_chunk))
        return out

    return run


def _agreement(table, values, reference) -> None:
    """Print, and demand, the criterion's agreement with its reference."""
    import numpy as np

    from testbed.errors import TestbedError

    finite = np.isfinite(reference)
    if not np.array_equal(finite, np.isfinite(values)):
        raise TestbedError("the criterion and its reference disagree on which plans are singular")
    worst = float(np.max(np.abs(values[finite] / reference[finite] - 1.0), initial=0.0))
    if worst > _AGREEMENT:
        raise TestbedError(f"the criterion differs from its reference by {worst:.2e} relative "
                           f"(more than {_AGREEMENT:g}): a change broke the arithmetic")
    table.note(f"rho0 agrees with the reference to {worst:.1e} relative; median "
               f"{np.median(values[finite]):.4f} mm")


def _rho0_rate(table, robot, args) -> None:
    """Rows of part 1 of the module docstring."""
    import numpy as np

    from testbed.bench.side_by_side import interleaved_best
    from testbed.criteria.rho0 import rho0_mm
    from testbed.criteria.rho0_reference import rho0_mm_reference
    from testbed.estimator.estimator_model import EstimatorModel
    from testbed.estimator.observation import observation_matrix
    from testbed.resolution import resolve

    rng = np.random.default_rng(args.seed)
    geometric = resolve("geometric", robot)
    model = EstimatorModel.nominal(geometric.parameters, robot)
    p, plans = len(model.parameters), args.plans
    per_chunk = max(1, args.chunk // M)
    q = robot.random_configurations(rng, plans * M).reshape(plans, M, 6)
    test_b = observation_matrix(model.chain.forward(geometric.test_pose_rad[None]), None,
                                model.parameters)
    sigma = geometric.scenario.sigma_mm

    def plan_b(s):
        pose = model.chain.forward(q[s].reshape(-1, 6))
        return observation_matrix(pose, None, model.parameters).reshape(-1, M, 3, p)

    every_b = np.concatenate([plan_b(slice(s, s + per_chunk)) for s in range(0, plans, per_chunk)])
    runs = [_chunked(lambda s, f=f: f(plan_b(s), test_b, sigma), plans, per_chunk)
            for f in (rho0_mm, rho0_mm_reference)]
    alone = [_chunked(lambda s, f=f: f(every_b[s], test_b, sigma), plans, per_chunk)
             for f in (rho0_mm, rho0_mm_reference)]
    times = interleaved_best(runs + alone, args.repeats)
    table.row(f"rho0 of random paper9 plans, m = {M}, p = {p} (kinematics + B + rho0)", "plans/s",
              plans / times[0], plans / times[1], ">= 150,000")
    table.row("  the criterion alone, on the same B", "plans/s", plans / times[2],
              plans / times[3])
    _agreement(table, alone[0](), alone[1]())


def _weighted_rho0_rate(table, robot, args) -> None:
    """Rows of part 2: ρ0 in the ``cell`` scenario, 22 parameters (the robot's, the base frame's,
    the SMR's) and every measurement whitened by its range-dependent covariance."""
    import numpy as np

    from testbed.bench.side_by_side import interleaved_best
    from testbed.criteria.rho0 import rho0_mm
    from testbed.criteria.rho0_reference import rho0_mm_reference
    from testbed.estimator.information import blind_plans
    from testbed.planning.objective import Objective
    from testbed.planning.problem import PlanningProblem
    from testbed.resolution import resolve

    problem = PlanningProblem(resolve("cell", robot), M)
    objective = Objective(problem)
    plans = args.cell_plans
    per_chunk = max(1, 2048 // M)  # the chunk of the objective (2,048 poses)
    q, force = problem.sample_experiments(np.random.default_rng(args.seed), plans * M)
    q, force = q.reshape(plans, M, -1), force.reshape(plans, M)
    every_b = np.concatenate([objective.observation(q[s : s + per_chunk], force[s : s + per_chunk])
                              for s in range(0, plans, per_chunk)])

    def reference(b):
        values = rho0_mm_reference(b, objective.test_b, objective.sigma_mm)
        return np.where(blind_plans(b, objective.parameters), np.inf, values)

    runs = [lambda: objective.rho0_mm(q, force),
            _chunked(lambda s: reference(objective.observation(q[s], force[s])), plans, per_chunk)]
    alone = [_chunked(lambda s, f=f: f(every_b[s], objective.test_b, objective.sigma_mm), plans,
                      per_chunk) for f in (rho0_mm, rho0_mm_reference)]
    times = interleaved_best(runs + alone, args.repeats)
    table.row(f"weighted rho0 of feasible cell plans, m = {M}, p = {len(objective.parameters)} "
              f"(+ W = Sigma^-1/2)", "plans/s", plans / times[0], plans / times[1], ">= 50,000")
    table.row("  the criterion alone, on the same B", "plans/s", plans / times[2],
              plans / times[3])
    _agreement(table, runs[0](), runs[1]())


def _monte_carlo_time(table, robot, trials: int, seed: int, name: str) -> None:
    """The row of part 3 for the plan of scenario ``name``."""
    import time

    import numpy as np

    from testbed.planning.random_plans import best_random_plan
    from testbed.resolution import resolve
    from testbed.truth.laser_tracker import LaserTracker
    from testbed.truth.simulated_robot import SimulatedRobot
    from testbed.truth.true_robot import TrueRobot
    from testbed.validation.monte_carlo import validate_plan

    scenario = resolve(name, robot)
    plan = best_random_plan(scenario, M, np.random.default_rng(seed), draws=100)
    truth = TrueRobot.draw(np.random.default_rng(seed), scenario.truth, robot, scenario.tracker)
    start = time.process_time()
    result = validate_plan(plan, scenario, SimulatedRobot.with_cell_loads(truth, robot),
                           LaserTracker.for_scenario(scenario, truth.tracker), trials=trials,
                           seed=seed)
    cpu = time.process_time() - start
    loaded = int(plan.wrench.force_magnitude_N().astype(bool).sum())
    table.row(f"Monte-Carlo, {name}, m = {M} ({loaded} loaded), {trials:,} trials", "s", cpu,
              goal="<= 2 s" if name == "cell" else "", higher_is_better=False)
    table.note(f"{result.time_s:.2f} s wall for the trials alone, {cpu:.2f} s CPU with the truth's "
               f"one-off simulation; {result.frame['iterations'].mean():.1f} solver iterations on average")
    table.note(f"rho0 predicted {result.predicted_rho0_mm:.5f} mm, empirical "
               f"{result.empirical_rho0_mm:.5f} mm [{result.ci_low_mm:.5f}, "
               f"{result.ci_high_mm:.5f}], ratio {result.ratio:.4f}")
