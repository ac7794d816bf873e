"""Genetic algorithm (Wu et al. Section 3, algorithm (iii)): population 50, 20 generations, 100 runs.

Each run is one task. Genes are the joint angles (and loads) themselves, as in Wu et al.'s Matlab
``ga`` on 6 m variables (n m for an arm of n joints); the operators follow that tool's defaults:

- elitism: the ``elite`` best plans pass unchanged;
- selection: tournaments of ``tournament`` plans;
- scattered crossover at the level of experiments (each child experiment is one parent's) with
  probability ``crossover``, so that the feasible poses are recombined whole;
- Gaussian mutation of each experiment with probability ``mutation``, of standard deviation
  ``mutation_scale`` of the joint ranges (and of the load rating), shrinking linearly to zero
  over the generations;
- repair: a mutated experiment that violates a constraint reverts to its parent's, which was
  feasible, so every member of every generation is feasible;
- beyond Matlab's operators, duplication: with probability ``duplication`` an experiment becomes a
  copy of another of the same plan moved by the generation's mutation (and repaired as a mutation
  is). Plans with poses close together are near optimal (Wu et al. Section 3.4 repeats poses
  outright) but out of reach of Gaussian mutation of single experiments. A plan holds each pose
  once (:mod:`testbed.planning.repeated_poses`; repeating is the repetition planner's), so the copy
  is moved, and one that lands on a pose of its plan is undone. It is off where m/2 poses could
  not identify the parameters.

Every pose is rounded to the controller's resolution when it is drawn or mutated, so that the
values are those of the poses the plan file holds.

The criterion is any of the criteria registry (values computed by kinematics, no pool).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from testbed.executors import spawn_streams
from testbed.planning.objective import Objective
from testbed.planning.plan import GeneticHistory
from testbed.planning.planners.planner import (
    Candidate,
    Planner,
    TaskRunner,
    finish,
    require_positive,
)
from testbed.planning.repeated_poses import shared_poses
from testbed.setting_values import check_real, check_whole, refuse


@dataclass(frozen=True)
class Evolution:
    """GA settings of one run (Wu et al.'s population 50 over 20 generations)."""

    population: int = 50
    generations: int = 20
    elite: int = 3
    tournament: int = 3
    crossover: float = 0.8
    mutation: float = 0.2
    mutation_scale: float = 0.1
    duplication: float = 0.15

    def __post_init__(self):
        key = "[plan.settings.evolution]"
        population = check_whole(f"{key} population", self.population, 1,
                                 "give the number of plans of a generation")
        check_whole(f"{key} generations", self.generations, 1, "give the number of generations")
        if check_whole(f"{key} elite", self.elite, 0, "give the plans kept unchanged") >= population:
            refuse(f"{key} elite", self.elite, f"leaves no child in a population of {population}",
                   "keep fewer plans unchanged than the population holds")
        check_whole(f"{key} tournament", self.tournament, 1, "give the plans of a tournament")
        for name in ("crossover", "mutation", "duplication"):
            check_real(f"{key} {name}", getattr(self, name), 0.0, 1.0, fix="give a probability")
        check_real(f"{key} mutation_scale", self.mutation_scale, 0.0,
                   fix="give the mutation's spread as a fraction of the joint ranges")


@dataclass(frozen=True)
class GeneticRun(Candidate):
    """A GA run's result (its best member) and ``best_by_generation``, shape (generations + 1,):
    the best value of its initial population, then after each generation."""

    best_by_generation: np.ndarray


@dataclass(frozen=True)
class GeneticAlgorithm(Planner):
    """Settings: ``runs`` independent GA runs (Wu et al.'s 100), each with ``evolution``."""

    name = "genetic"
    budget_setting = "runs"
    quick_settings = {"runs": 3}
    runs: int = 100
    evolution: Evolution = Evolution()

    def __post_init__(self):
        require_positive(self.name, runs=self.runs)

    def plan(self, problem, seed, executor=None, progress=None):
        runner = TaskRunner(executor, progress)
        runs = run_genetic(problem, self, seed, runner)
        return finish(problem, self, seed, runs, runner, ga_history=genetic_history(runs))


def run_genetic(problem, planner: GeneticAlgorithm, seed, runner: TaskRunner,
                phase: str = "genetic: GA runs") -> list[GeneticRun]:
    """Every run's result, in run order; ``phase`` names them in the progress."""
    tasks = [(problem, stream, planner.evolution) for stream in spawn_streams(seed, planner.runs)]
    return runner.run(_genetic_task, tasks, phase)


def genetic_history(runs: list[GeneticRun]) -> GeneticHistory:
    """The runs' best values per generation, one row per run in run order."""
    return GeneticHistory(np.stack([run.best_by_generation for run in runs]))


def _genetic_task(task) -> GeneticRun:
    problem, stream, evo = task
    rng = np.random.default_rng(stream)
    objective = Objective(problem)
    m, size = problem.m, evo.population
    q, force = problem.sample_experiments(rng, size * m)
    q, force = q.reshape(size, m, -1), force.reshape(size, m)
    values = objective.values(q, force)
    best_by_generation = np.empty(evo.generations + 1)
    best_by_generation[0] = values.min()
    span = problem.robot.upper_rad - problem.robot.lower_rad
    # copies only where a plan of m/2 distinct poses still identifies the parameters
    duplicate = evo.duplication > 0 and 3 * (m // 2) >= len(problem.parameters)
    for generation in range(evo.generations):
        order = np.argsort(values, kind="stable")
        n_child = size - evo.elite
        parents = _tournament(rng, values, 2 * n_child, evo.tournament).reshape(n_child, 2)
        take_second = (rng.random((n_child, m)) < 0.5) & (rng.random((n_child, 1)) < evo.crossover)
        pick = np.where(take_second, parents[:, 1:2], parents[:, 0:1])
        child_q = q[pick, np.arange(m)]
        child_f = force[pick, np.arange(m)]
        shrink = 1.0 - generation / evo.generations
        mutate = rng.random((n_child, m)) < evo.mutation
        spread = evo.mutation_scale * shrink * span
        noise = rng.normal(size=child_q.shape) * spread
        new_q = problem.robot.round_to_controller(
            np.clip(child_q + mutate[..., None] * noise, *problem.joint_bounds_rad))
        new_f = child_f
        if problem.loaded:
            load_noise = rng.normal(size=(n_child, m)) * evo.mutation_scale * shrink
            new_f = np.clip(child_f + mutate * load_noise * problem.max_force_N,
                            problem.min_force_N, problem.max_force_N)
            if not problem.loads_required:
                new_f = np.where(child_f == 0.0, 0.0, new_f)
        keep = mutate.copy()  # only a mutated experiment needs checking (MuJoCo's C5-C7 cost)
        keep[mutate] = problem.is_feasible(new_q[mutate], new_f[mutate])
        child_q = np.where(keep[..., None], new_q, child_q)
        child_f = np.where(keep, new_f, child_f)
        if duplicate:
            child_q, child_f = _near_copies(problem, rng, child_q, child_f, evo.duplication, spread)
        elite = order[: evo.elite]
        q = np.concatenate([q[elite], child_q])
        force = np.concatenate([force[elite], child_f])
        values = np.concatenate([values[elite], objective.values(child_q, child_f)])
        best_by_generation[generation + 1] = values.min()
    best = int(np.argmin(values))
    evaluations = size + evo.generations * (size - evo.elite)
    return GeneticRun(q[best], force[best], float(values[best]), evaluations,
                      np.array([values[best]]), best_by_generation)


def _near_copies(problem, rng, q, force, probability: float, spread):
    """Plans (N, m, n) and loads (N, m) with experiments, each with ``probability``, replaced by
    another of the same plan moved by a mutation of ``spread`` (n,) [rad]: it lets the search reach
    plans with poses close together, which Wu et al.'s Section 3.4 finds near-optimal. A moved
    copy that violates a constraint, or lands on a pose of its plan, is undone."""
    n_plans, m = force.shape
    copy = rng.random((n_plans, m)) < probability
    source = rng.integers(0, m, size=(n_plans, m))
    rows = np.arange(n_plans)[:, None]
    moved = problem.robot.round_to_controller(np.clip(
        q[rows, source] + rng.normal(size=q.shape) * spread, *problem.joint_bounds_rad))
    keep = copy.copy()  # only the copies need checking (MuJoCo's collisions cost)
    keep[copy] = problem.is_feasible(moved[copy], force[rows, source][copy])
    while True:  # undo the copies that meet another pose, until none does (all undone: the plans)
        clash = keep & shared_poses(np.where(keep[..., None], moved, q))
        if not clash.any():
            return np.where(keep[..., None], moved, q), np.where(keep, force[rows, source], force)
        keep &= ~clash


def _tournament(rng, values, n, size):
    """Indices of ``n`` tournament winners (least value among ``size`` random members)."""
    entrants = rng.integers(0, len(values), size=(n, size))
    return entrants[np.arange(n), np.argmin(values[entrants], axis=1)]
