"""Exchange algorithm (Fedorov 1972; Mitchell's DETMAX 1974): the classical design-of-experiments
answer, beyond Wu et al., for comparison.

A large pool of feasible experiments is drawn once per plan (from the first stream of the seed)
and their observation matrices B are computed once. A start is m random pool members; the
algorithm then sweeps the plan's positions, replacing each experiment by the pool member that
lowers the criterion most (every candidate evaluated in one batch, from the precomputed B only,
without kinematics; for ρ0 by a rank-r update of the rest of the plan,
:func:`~testbed.criteria.rho0.rho0_mm_one_replaced`, and the best candidate's value then
recomputed in full), until a full sweep improves nothing. Repeated experiments are allowed, as in
Wu et al.'s Section 3.4. Loaded experiments in the pool carry the full rated load, the most
informative one. Works with every criterion of the registry.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from testbed.criteria.registry import RHO0, criterion_values
from testbed.criteria.rho0 import rho0_mm_one_replaced
from testbed.estimator.information import blind_columns, blind_plans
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

_CANDIDATE_CHUNK = 4096  # candidates per batched criterion evaluation


@dataclass(frozen=True)
class Exchange(Planner):
    """Settings: ``starts`` random starting plans, ``pool`` feasible experiments, at most
    ``sweeps`` sweeps per start, ``starts_per_task``."""

    name = "exchange"
    budget_setting = "starts"
    quick_settings = {"starts": 2, "pool": 200, "sweeps": 2}
    starts: int = 20
    pool: int = 5_000
    sweeps: int = 10
    starts_per_task: int = 5

    def __post_init__(self):
        require_positive(self.name, starts=self.starts, pool=self.pool, sweeps=self.sweeps,
                         starts_per_task=self.starts_per_task)

    def plan(self, problem, seed, executor=None, progress=None):
        pool_stream, start_stream = spawn_streams(seed, 2)
        q, force = problem.sample_experiments(np.random.default_rng(pool_stream), self.pool)
        if problem.loaded:
            force = np.where(force > 0, problem.max_force_N, 0.0)
        pool_b = Objective(problem).observation(q, force)
        sizes = task_sizes(self.starts, self.starts_per_task)
        streams = spawn_streams(start_stream, len(sizes))
        tasks = [(problem, q, force, pool_b, n, self.sweeps, stream)
                 for n, stream in zip(sizes, streams, strict=True)]
        runner = TaskRunner(executor, progress)
        found = runner.run(_exchange_task, tasks, f"{self.name}: exchange starts")
        return finish(problem, self, seed, found, runner)


def _exchange_task(task) -> Candidate:
    problem, pool_q, pool_f, pool_b, n, sweeps, stream = task
    rng = np.random.default_rng(stream)
    objective = Objective(problem)
    m, size = problem.m, len(pool_q)

    def values(b):
        values = criterion_values(problem.criterion, b, objective.test_b, objective.sigma_mm)
        return np.where(blind_plans(b, objective.parameters), np.inf, values)

    column_squares = np.einsum("crp,crp->cp", pool_b, pool_b)  # of each pool member's B

    def scores(chosen, position):
        """The criterion of the plan with ``position`` replaced by each pool member, (size,)."""
        if problem.criterion == RHO0:
            updated = rho0_mm_one_replaced(pool_b[chosen], position, pool_b, objective.test_b,
                                           objective.sigma_mm)
            if updated is not None:
                rest = column_squares[np.delete(chosen, position)].sum(axis=0)
                blind = blind_columns(np.sqrt(rest + column_squares), objective.parameters)
                return np.where(blind, np.inf, updated)
        out = np.empty(size)
        for start in range(0, size, _CANDIDATE_CHUNK):
            candidates = np.arange(start, min(start + _CANDIDATE_CHUNK, size))
            trial = np.broadcast_to(chosen, (len(candidates), m)).copy()
            trial[:, position] = candidates
            out[candidates] = values(pool_b[trial])
        return out

    finals, plans, evaluations = [], [], 0
    for _ in range(n):
        chosen = rng.integers(0, size, size=m)
        value = float(values(pool_b[chosen][None])[0])
        evaluations += 1
        for _ in range(sweeps):
            improved = False
            for position in range(m):
                best = int(np.argmin(scores(chosen, position)))
                evaluations += size
                trial = chosen.copy()
                trial[position] = best
                score = float(values(pool_b[trial][None])[0])  # in full, as the plan will be
                if score < value * (1 - 1e-12):
                    chosen, value, improved = trial, score, True
            if not improved:
                break
        finals.append(value)
        plans.append(chosen.copy())
    best = int(np.argmin(finals))
    return Candidate(pool_q[plans[best]], pool_f[plans[best]], finals[best], evaluations,
                     np.array(finals))
