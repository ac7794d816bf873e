"""The planner interface, and what every planner shares: running tasks and building the Plan.

A planner is a frozen dataclass of its settings (the paper's values as defaults) with one method,
:meth:`Planner.plan`. It splits its budget into a fixed number of tasks, each with its own
``SeedSequence`` child, runs them on an executor and keeps the best result, so that a plan depends
on the seed only — not on the executor or the number of workers.
"""

from __future__ import annotations

import dataclasses
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pandas as pd

from testbed.errors import PlanningError
from testbed.executors import Executor, make_executor
from testbed.planning.objective import Objective
from testbed.planning.plan import HISTORY_COLUMNS, GeneticHistory, HybridStages, Plan
from testbed.planning.problem import PlanningProblem
from testbed.planning.repeated_poses import distinct_plans, repeated_poses
from testbed.pose_set import PoseSet
from testbed.robot.wrench import Wrench
from testbed.toml_io import read_table


@dataclass(frozen=True)
class Candidate:
    """The best plan of one task: configurations (m, n) [rad], loads (m,) [N], its value, the
    evaluations it cost and the values of every run/start/plan the task tried (``outcomes``)."""

    q_rad: np.ndarray
    force_N: np.ndarray
    value: float
    evaluations: int
    outcomes: np.ndarray


class Planner(ABC):
    """Chooses the experiments of a planning problem.

    Class attributes:
        name: Registry name (``python -m testbed plan --planner NAME``).
        budget_setting: The setting that ``--budget`` sets.
        quick_settings: The settings of ``--quick`` (a ``[plan.settings]`` table): budgets small
            enough for seconds that still run every stage of the planner.
    """

    name: ClassVar[str]
    budget_setting: ClassVar[str]
    quick_settings: ClassVar[dict]

    @abstractmethod
    def plan(self, problem: PlanningProblem, seed: int, executor: Executor | None = None,
             progress=None) -> Plan:
        """The best plan found for ``problem`` from ``seed``.

        Args:
            problem: The planning problem.
            seed: Seed of every random choice; the plan depends on it only.
            executor: Where tasks run; None runs them serially.
            progress: Optional tqdm-like object (``set_description(phase)``, ``reset(total=)``,
                ``update(n)``).
        """

    def settings(self) -> dict:
        return dataclasses.asdict(self)

    def with_budget(self, budget: int) -> Planner:
        """The same planner with its main budget (``budget_setting``) replaced."""
        return dataclasses.replace(self, **{self.budget_setting: budget})

    def quick(self) -> Planner:
        """The same planner at its quick budget (``quick_settings`` over its settings)."""
        return read_table(self, self.quick_settings, f"{self.name} planner", "plan.settings",
                          noun="setting")


def require_positive(planner: str, **settings) -> None:
    """Raise a PlanningError for a setting (budget, size, count) that is not a positive integer."""
    for key, value in settings.items():
        if not isinstance(value, (int, np.integer)) or value < 1:
            raise PlanningError(
                f"{planner}: {key} = {value!r} leaves nothing to search; set it to a positive "
                f"integer (e.g. --budget 100)"
            )


def task_sizes(total: int, per_task: int) -> list[int]:
    """Split ``total`` units into tasks of ``per_task`` (the last one smaller): a split that
    depends on the budget only, never on the number of workers."""
    return [min(per_task, total - start) for start in range(0, total, per_task)]


class TaskRunner:
    """Runs a planner's tasks on an executor, timing them for the history."""

    def __init__(self, executor: Executor | None, progress=None):
        self.executor = executor
        self.progress = progress
        self.start = time.perf_counter()
        self.rows: list[tuple[int, float, float]] = []
        self.evaluations = 0
        self.best = np.inf

    def run(self, fn, tasks: list, phase: str) -> list[Candidate]:
        """Run ``fn`` on every task; the progress, restarted at 0, names ``phase`` (``"hybrid:
        gradient stage"``), so that a planner of two stages says which one it is in."""
        executor = self.executor or make_executor(1)
        if self.progress is not None:
            self.progress.set_description(phase)
            self.progress.reset(total=len(tasks))
        times: dict[int, float] = {}
        order: list[int] = []

        def done(index: int) -> None:
            times[index] = self.elapsed_s
            order.append(index)
            if self.progress is not None:
                self.progress.update(1)

        results = executor.map(fn, tasks, on_done=done)
        for index in order:  # completion order: the history is best-so-far against time
            candidate = results[index]
            self.evaluations += candidate.evaluations
            self.best = min(self.best, candidate.value)
            self.rows.append((self.evaluations, times[index], self.best))
        return results

    @property
    def elapsed_s(self) -> float:
        return time.perf_counter() - self.start

    def history(self) -> pd.DataFrame:
        return pd.DataFrame(self.rows, columns=list(HISTORY_COLUMNS))


def _best_of(candidates: list[Candidate]) -> Candidate:
    """The candidate of least value (the first one on ties, so task order decides)."""
    values = np.array([c.value for c in candidates])
    return candidates[int(np.argmin(values))]


def finish(problem: PlanningProblem, planner: Planner, seed: int, candidates: list[Candidate],
           runner: TaskRunner, ga_history: GeneticHistory | None = None,
           hybrid_stages: HybridStages | None = None) -> Plan:
    """Check the best of the tasks' candidates against every constraint (its poses on the
    controller's resolution, each once) and build the Plan (with the stages the GA and the hybrid
    record, passed through).

    Raises:
        PlanningError: no feasible plan was found (with what to change).
    """
    best = _best_of(candidates)
    outcomes = np.concatenate([c.outcomes for c in candidates])
    if not np.isfinite(best.value):
        raise PlanningError(
            f"{planner.name}: no plan that identifies {problem.parameters.names} was found; "
            f"raise the budget or m, or relax the constraints"
        )
    # the poses as the controller takes them: what was scored, and what the plan file holds
    q, force = problem.robot.round_to_controller(best.q_rad), best.force_N
    if not np.array_equal(q, best.q_rad):
        raise PlanningError(f"{planner.name}: internal error, the best plan was scored on poses "
                            f"off the controller's resolution")
    if not np.all(problem.is_feasible(q, force)):
        raise PlanningError(
            f"{planner.name}: internal error, the best plan violates the work-cell constraints"
        )
    if not distinct_plans(q):
        raise PlanningError(f"{planner.name}: internal error, the best plan holds a pose twice "
                            f"(poses {', '.join(str(i + 1) for i in np.flatnonzero(repeated_poses(q)))})")
    objective = Objective(problem)
    experiments = PoseSet(q, Wrench(problem.force_vectors(force), np.zeros((len(q), 3)))
                          ).each_target(problem.target_indices)
    summary = {}
    if len(outcomes):
        finite = outcomes[np.isfinite(outcomes)]
        summary = {"n": int(len(outcomes)), "n_finite": int(len(finite))}
        if len(finite):
            summary |= {"min": float(finite.min()), "mean": float(finite.mean()),
                        "max": float(finite.max())}
    return Plan(
        experiments=experiments,
        rho0_mm=float(objective.rho0_mm(q[None], force[None])[0]),
        criterion=problem.criterion,
        value=float(objective.values(q[None], force[None])[0]),
        conditioning=float(objective.conditioning(q[None], force[None])[0]),
        scenario=problem.scenario.name,
        planner=planner.name,
        settings=planner.settings(),
        seed=int(seed),
        evaluations=int(runner.evaluations),
        wall_time_s=runner.elapsed_s,
        history=runner.history(),
        outcomes=summary,
        ga_history=ga_history,
        hybrid_stages=hybrid_stages,
        robot=problem.robot,
    )
