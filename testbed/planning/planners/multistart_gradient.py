"""Multistart gradient search (Wu et al. Section 3, algorithm (ii)), all starts of a task at once.

Instead of one scipy call per start, every start of a task is a row of one batch, descended
together by projected Adam on f = log ρ0² + w·penalty with the analytic gradient of
:class:`~testbed.planning.objective.Objective`:

- joint angles (C1) and load magnitudes (C2) are clipped to their boxes after every step;
- the nonlinear constraints (C3 tilt, C4 height/radius/box) enter as a quadratic penalty whose
  weight w grows geometrically over the iterations, from almost nothing: the optima lie on the
  constraint boundaries, and a weak early penalty lets the search cross them (a strong one from
  the start cost 5 % of ρ0 at m = 12);
- the step size decays on a cosine schedule over a fixed number of iterations;
- each start keeps the best *feasible* plan it visited (its start is feasible, so there is one):
  every returned plan satisfies all constraints exactly, without a separate repair step. In a
  cell, C7 (the SMR facing the tracker) is part of the penalty. Every ``_MUJOCO_CHECK_EVERY``
  steps MuJoCo checks each pose (the robot's collisions with itself and the floor; C5-C7 in a
  cell): a pose it refuses goes back to its value in the start's best plan, so the iterate is
  feasible again and the search goes on from there, and only such checked plans can become the
  best (pose-wise repair, as the GA reverts a mutated experiment);
- the iterate moves freely, but it is scored at its poses rounded to the controller's resolution,
  and those rounded poses are what a start keeps: the plan is the one scored. Two poses of a plan
  that round to the same angles (the optimum pulls poses together, Wu et al. Section 3.4) are
  kept distinct: they go back to their values in the start's best plan, which holds every pose
  once (:mod:`testbed.planning.repeated_poses`), and the search goes on from there.

The log makes the search scale-free: ρ0² spans orders of magnitude between starts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from testbed.criteria.registry import RHO0
from testbed.errors import PlanningError
from testbed.executors import spawn_streams
from testbed.planning.objective import Objective
from testbed.planning.planners.planner import (
    Candidate,
    Planner,
    TaskRunner,
    finish,
    require_positive,
    task_sizes,
)
from testbed.planning.repeated_poses import distinct_plans, shared_poses
from testbed.setting_values import check_real, check_whole

_MUJOCO_CHECK_EVERY = 10  # steps between MuJoCo's checks and repairs of every pose


@dataclass(frozen=True)
class Descent:
    """Settings of the batched projected Adam descent.

    Attributes:
        iterations: Gradient steps per start (each one criterion + gradient evaluation).
        step_rad: Initial Adam step of the joint angles, in [rad]; decays to ``final_fraction``.
        final_fraction: Last step as a fraction of the first.
        penalty_start, penalty_end: Weight of the constraint penalty at the first and last step.
    """

    iterations: int = 300
    step_rad: float = 0.02
    final_fraction: float = 0.01
    penalty_start: float = 0.01
    penalty_end: float = 1000.0

    def __post_init__(self):
        key = "[plan.settings.descent]"
        check_whole(f"{key} iterations", self.iterations, 1, "give the gradient steps per start")
        check_real(f"{key} step_rad", self.step_rad, 0.0, low_open=True, unit="rad",
                   fix="give the first step of the joint angles")
        check_real(f"{key} final_fraction", self.final_fraction, 0.0, 1.0, low_open=True,
                   fix="give the last step as a fraction of the first")
        for name in ("penalty_start", "penalty_end"):
            check_real(f"{key} {name}", getattr(self, name), 0.0, low_open=True,
                       fix="give a positive weight of the constraint penalty")


def descend(problem, q_rad: np.ndarray, force_N: np.ndarray, descent: Descent):
    """Descend every start of a batch; the best feasible plan each start visited.

    Args:
        q_rad: Feasible starting plans, shape (S, m, n), in [rad].
        force_N: Their loads, shape (S, m), in [N].

    Returns:
        ``(q (S, m, n), force (S, m), rho0_mm (S,), evaluations)``.
    """
    objective = Objective(problem)
    lower, upper = problem.joint_bounds_rad
    f_max = max(problem.max_force_N, 1e-9)
    q = np.clip(np.array(q_rad, dtype=float), lower, upper)
    s = np.array(force_N, dtype=float) / f_max  # loads scaled to [0, 1]
    best_q, best_s = q.copy(), s.copy()
    best = np.full(q.shape[0], np.inf)
    moments = [np.zeros_like(q), np.zeros_like(q), np.zeros_like(s), np.zeros_like(s)]
    beta1, beta2, eps = 0.9, 0.999, 1e-12
    n = descent.iterations
    rounded = problem.robot.round_to_controller
    best_q = rounded(best_q)
    for it in range(n + 1):
        frac = it / max(n, 1)
        weight = descent.penalty_start * (descent.penalty_end / descent.penalty_start) ** frac
        checked = it % _MUJOCO_CHECK_EVERY == 0 or it == n
        q, commanded, distinct = _keep_distinct(q, rounded(q), best_q, rounded)
        if checked and it > 0:  # repair: a pose MuJoCo refuses goes back to the best plan's
            ok = problem.is_feasible(commanded, s * f_max)
            q, s = np.where(ok[..., None], q, best_q), np.where(ok, s, best_s)
            q, commanded, distinct = _keep_distinct(q, rounded(q), best_q, rounded)
        _, dq, ds, rho2, feasible = objective.search_terms(commanded, s * f_max, weight)
        better = feasible & distinct & (rho2 < best) & checked
        best = np.where(better, rho2, best)
        best_q[better], best_s[better] = commanded[better], s[better]
        if it == n:
            break
        step = descent.step_rad * (descent.final_fraction + (1 - descent.final_fraction)
                                   * 0.5 * (1 + np.cos(np.pi * frac)))
        q = np.clip(q - step * _adam(moments[0], moments[1], dq, it, beta1, beta2, eps),
                    lower, upper)
        if problem.loaded:
            ds = ds * f_max
            s = np.clip(s - step * _adam(moments[2], moments[3], ds, it, beta1, beta2, eps),
                        0.0, 1.0)
    return best_q, best_s * f_max, np.sqrt(best), q.shape[0] * (n + 1)


def _keep_distinct(q, commanded, best_q, rounded):
    """The iterate (S, m, n) with each pose that rounds onto another pose of its plan back at its
    value in the best plan (S, m, n), until none does; then its rounded poses and, shape (S,),
    whether each plan holds every pose once (a start whose best plan does not is never kept)."""
    for _ in range(q.shape[1]):
        clash = shared_poses(commanded)
        if not clash.any():  # the common case: no pose shared, so every plan is distinct
            return q, commanded, np.ones(q.shape[0], dtype=bool)
        clash &= ~np.all(q == best_q, axis=-1)  # a pose at its best plan's value stays there
        if not clash.any():
            break
        q = np.where(clash[..., None], best_q, q)
        commanded = rounded(q)
    return q, commanded, distinct_plans(commanded)


def _adam(m1, m2, grad, it, beta1, beta2, eps):
    """One Adam direction (updates the moment estimates in place)."""
    m1 *= beta1
    m1 += (1 - beta1) * grad
    m2 *= beta2
    m2 += (1 - beta2) * grad * grad
    m_hat = m1 / (1 - beta1 ** (it + 1))
    v_hat = m2 / (1 - beta2 ** (it + 1))
    return m_hat / (np.sqrt(v_hat) + eps)


def require_rho0(problem, planner: str) -> None:
    if problem.criterion != RHO0:
        raise PlanningError(
            f"{planner} follows the analytic gradient of rho0 only, not '{problem.criterion}'; "
            f"use --criterion rho0, or the random, genetic or exchange planner for other criteria"
        )


@dataclass(frozen=True)
class MultistartGradient(Planner):
    """Settings: ``starts`` (Wu et al.'s 5,000), ``starts_per_task``, and the descent's."""

    name = "gradient"
    budget_setting = "starts"
    quick_settings = {"starts": 4, "descent": {"iterations": 20}}
    starts: int = 5_000
    starts_per_task: int = 250
    descent: Descent = Descent()

    def __post_init__(self):
        require_positive(self.name, starts=self.starts, starts_per_task=self.starts_per_task)

    def plan(self, problem, seed, executor=None, progress=None):
        require_rho0(problem, self.name)
        sizes = task_sizes(self.starts, self.starts_per_task)
        streams = spawn_streams(seed, len(sizes))
        tasks = [(problem, n, stream, self.descent)
                 for n, stream in zip(sizes, streams, strict=True)]
        runner = TaskRunner(executor, progress)
        candidates = runner.run(_gradient_task, tasks, f"{self.name}: descents")
        return finish(problem, self, seed, candidates, runner)


def _gradient_task(task) -> Candidate:
    """Descend ``n`` random starts of one task."""
    problem, n, stream, descent = task
    q, force = problem.sample_experiments(np.random.default_rng(stream), n * problem.m)
    q, force, rho0, evaluations = descend(problem, q.reshape(n, problem.m, -1),
                                          force.reshape(n, problem.m), descent)
    best = int(np.argmin(rho0))
    return Candidate(q[best], force[best], float(rho0[best]), evaluations, rho0)
