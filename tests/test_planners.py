"""Every planner returns a feasible plan; the searches beat random search; repetition is exact;
bad settings fail before any work with a message that says what to change."""

from __future__ import annotations

import numpy as np
import pytest
from kr270 import on_kr270

from testbed.errors import PlanningError
from testbed.planning.objective import Objective
from testbed.planning.plan import Plan
from testbed.planning.planners import (
    PLANNERS,
    Exchange,
    GeneticAlgorithm,
    Hybrid,
    MultistartGradient,
    RandomSearch,
    Repetition,
    factorization_table,
    get_planner,
)
from testbed.planning.planners.genetic import Evolution
from testbed.planning.planners.multistart_gradient import Descent
from testbed.planning.problem import PlanningProblem
from testbed.scenario import Constraints

SMALL = {
    "random": RandomSearch(plans=200, plans_per_task=100),
    "gradient": MultistartGradient(starts=4, starts_per_task=2, descent=Descent(iterations=60)),
    "genetic": GeneticAlgorithm(runs=3, evolution=Evolution(population=20, generations=5)),
    "hybrid": Hybrid(runs=4, evolution=Evolution(population=20, generations=5),
                     descent=Descent(iterations=60)),
    "exchange": Exchange(starts=2, pool=300, sweeps=2, starts_per_task=1),
    "repetition": Repetition(2, RandomSearch(plans=100)),
}


@pytest.fixture(scope="module")
def problems():
    return {name: PlanningProblem(on_kr270(name), m) for name, m in
            (("geometric", 6), ("elastostatic", 4), ("combined", 10))}


def test_every_registered_planner_has_a_small_setting_here():
    assert set(SMALL) == set(PLANNERS)
    assert get_planner("hybrid") is Hybrid


@pytest.mark.parametrize("scenario", ["geometric", "elastostatic", "combined"])
@pytest.mark.parametrize("name", sorted(SMALL))
def test_every_planner_returns_a_plan_meeting_every_constraint(problems, scenario, name):
    problem = problems[scenario]
    plan = SMALL[name].plan(problem, seed=3)
    exp = plan.experiments
    assert len(exp) == problem.m
    assert np.all(problem.feasibility.is_feasible(exp.q_rad, exp.wrench.force_N))
    force = exp.wrench.force_magnitude_N()
    assert np.all(force <= problem.max_force_N)
    if problem.loads_required:
        assert np.all(force > 0)
    # the reported rho0 is the plan's, recomputed independently of the planner
    b = Objective(problem).observation(exp.q_rad, force)
    from testbed.criteria.rho0 import rho0_mm

    assert plan.rho0_mm == pytest.approx(
        float(rho0_mm(b, Objective(problem).test_b, problem.scenario.sigma_mm)), rel=1e-9)
    assert plan.evaluations > 0 and len(plan.history) > 0
    assert np.all(np.diff(plan.history["best"]) <= 0)


def test_gradient_and_hybrid_beat_random_search_on_the_geometric_scenario(problems):
    problem = problems["geometric"]
    random = RandomSearch(plans=2000).plan(problem, seed=5)
    gradient = MultistartGradient(starts=8, descent=Descent(iterations=150)).plan(problem, seed=5)
    hybrid = Hybrid(runs=10, evolution=Evolution(population=30, generations=10),
                    descent=Descent(iterations=150)).plan(problem, seed=5)
    assert gradient.rho0_mm < random.rho0_mm
    assert hybrid.rho0_mm < random.rho0_mm


def test_repeating_an_m0_plan_k_times_divides_rho0_by_the_square_root_of_k(problems):
    problem = PlanningProblem(on_kr270("geometric"), 12)
    inner = RandomSearch(plans=100)
    base = inner.plan(problem.with_m(3), seed=9)
    repeated = Repetition(4, inner).plan(problem, seed=9)
    assert repeated.m == 12
    np.testing.assert_array_equal(repeated.experiments.q_rad[::4], base.experiments.q_rad)
    exp = repeated.experiments
    direct = Objective(problem).rho0_mm(exp.q_rad, exp.wrench.force_magnitude_N())
    assert float(direct) == pytest.approx(base.rho0_mm / 2.0, rel=1e-12)
    assert repeated.rho0_mm == pytest.approx(base.rho0_mm / 2.0, rel=1e-12)


def test_factorization_table_lists_every_identifiable_factorization():
    table = factorization_table(PlanningProblem(on_kr270("geometric"), 12), RandomSearch(plans=50), seed=1)
    assert list(table["m0"]) == [12, 6, 4, 3]
    assert list(table["k"]) == [1, 2, 3, 4]
    np.testing.assert_allclose(table["rho0_mm"], table["rho0_m0_mm"] / np.sqrt(table["k"]))


def test_plan_files_round_trip(problems, tmp_path):
    plan = SMALL["random"].plan(problems["combined"], seed=2)
    csv, js = plan.write(tmp_path / "plan.csv")
    assert csv.is_file() and js.is_file() and js.name == "plan.json"
    back = Plan.read(csv, plan.robot)
    np.testing.assert_allclose(back.experiments.q_rad, plan.experiments.q_rad, atol=1e-12)
    np.testing.assert_allclose(back.experiments.wrench.force_N, plan.experiments.wrench.force_N)
    assert back.rho0_mm == plan.rho0_mm and back.seed == 2 and back.planner == "random"
    assert back.history.equals(plan.history)


def test_too_few_experiments_fail_with_the_minimum():
    with pytest.raises(PlanningError, match=r"use m >= 3"):
        PlanningProblem(on_kr270("geometric"), 2)
    with pytest.raises(PlanningError, match=r"use m >= 5"):
        PlanningProblem(on_kr270("combined"), 4)


def test_constraints_that_admit_no_pose_fail_with_what_to_relax():
    with pytest.raises(PlanningError, match=r"C4 SMR height fails on (\d+) of \1 .*rules out the "
                                             r"most: lower \[constraints\] min_smr_height_mm"):
        PlanningProblem(on_kr270("geometric"), 6, constraints=Constraints(min_smr_height_mm=10_000.0))


@pytest.mark.parametrize("planner", ["random", "gradient", "genetic", "hybrid", "exchange"])
def test_a_zero_budget_fails_with_what_to_set(planner):
    with pytest.raises(PlanningError, match="positive integer"):
        get_planner(planner)().with_budget(0)


def test_repetition_that_leaves_too_few_poses_names_the_possible_k():
    with pytest.raises(PlanningError, match=r"among 1, 2, 3, 4"):
        Repetition(6, RandomSearch(plans=10)).plan(PlanningProblem(on_kr270("geometric"), 12), seed=0)
    with pytest.raises(PlanningError, match="does not divide"):
        Repetition(5, RandomSearch(plans=10)).plan(PlanningProblem(on_kr270("geometric"), 12), seed=0)


def test_gradient_planners_refuse_criteria_other_than_rho0():
    problem = PlanningProblem(on_kr270("geometric"), 6, criterion="d_optimality")
    with pytest.raises(PlanningError, match="rho0 only"):
        SMALL["gradient"].plan(problem, seed=0)
    with pytest.raises(PlanningError, match="unknown criterion"):
        PlanningProblem(on_kr270("geometric"), 6, criterion="nope")


@pytest.mark.parametrize("name", ["random", "genetic", "exchange"])
def test_search_planners_optimise_a_classical_criterion(name):
    problem = PlanningProblem(on_kr270("geometric"), 4, criterion="d_optimality")
    from testbed.criteria.classical import d_optimality

    plan = SMALL[name].plan(problem, seed=4)
    b = Objective(problem).observation(plan.experiments.q_rad)
    assert plan.criterion == "d_optimality"
    assert plan.value == pytest.approx(-float(d_optimality(b)), rel=1e-9)


def test_same_seed_same_plan_and_another_seed_another_plan(problems):
    planner = SMALL["genetic"]
    a = planner.plan(problems["geometric"], seed=1).experiments.q_rad
    b = planner.plan(problems["geometric"], seed=1).experiments.q_rad
    c = planner.plan(problems["geometric"], seed=2).experiments.q_rad
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


def _rho0_mm(problem, q_rad, force_N):
    """ρ0 of plans (S, m, 6) recomputed from their observation matrices, not by a planner."""
    from testbed.criteria.rho0 import rho0_mm

    objective = Objective(problem)
    b = objective.observation(q_rad, force_N)
    return np.array([float(rho0_mm(bi, objective.test_b, problem.scenario.sigma_mm))
                     for bi in b])


@pytest.fixture(scope="module")
def hybrid_plan(problems):
    """A hybrid whose every GA run starts a descent, so that every run's result is visible."""
    planner = Hybrid(runs=5, evolution=Evolution(population=20, generations=6), starts_fraction=1.0,
                     starts_per_task=2, descent=Descent(iterations=40))
    return planner, planner.plan(problems["geometric"], seed=11)


def test_ga_history_never_rises_and_ends_at_each_runs_result(problems, hybrid_plan):
    planner, plan = hybrid_plan
    history = plan.ga_history
    assert history.best_by_generation.shape == (5, 7)
    assert np.all(np.diff(history.best_by_generation, axis=1) <= 0)
    stages = plan.hybrid_stages
    assert sorted(stages.ga_run) == list(range(5))
    recomputed = _rho0_mm(problems["geometric"], stages.start_q_rad, stages.start_force_N)
    np.testing.assert_allclose(history.final[stages.ga_run], recomputed, rtol=1e-9)
    # the first history rows are the GA's tasks, one per run, each of a known cost
    evo = planner.evolution
    per_run = evo.population + evo.generations * (evo.population - evo.elite)
    assert plan.history["evaluations"].iloc[history.runs - 1] == history.runs * per_run


def test_genetic_plan_is_the_best_final_value_of_its_history(problems):
    plan = SMALL["genetic"].plan(problems["elastostatic"], seed=6)
    assert plan.ga_history.best_by_generation.shape == (3, 6)
    assert np.all(np.diff(plan.ga_history.best_by_generation, axis=1) <= 0)
    assert plan.value == pytest.approx(plan.ga_history.final.min(), rel=1e-12)
    assert plan.hybrid_stages is None
    assert SMALL["random"].plan(problems["elastostatic"], seed=6).ga_history is None


def test_hybrid_starts_are_the_best_ga_results_and_its_solutions_no_worse(problems):
    problem = problems["geometric"]
    plan = SMALL["hybrid"].plan(problem, seed=3)
    stages, final = plan.hybrid_stages, plan.ga_history.final
    assert stages.starts == 2  # the best half of 4 runs
    np.testing.assert_array_equal(stages.start_rho0_mm, final[stages.ga_run])
    np.testing.assert_array_equal(stages.start_rho0_mm, np.sort(final)[:2])
    np.testing.assert_allclose(_rho0_mm(problem, stages.start_q_rad, stages.start_force_N),
                               stages.start_rho0_mm, rtol=1e-9)
    np.testing.assert_allclose(_rho0_mm(problem, stages.solution_q_rad, stages.solution_force_N),
                               stages.solution_rho0_mm, rtol=1e-9)
    assert np.all(stages.solution_rho0_mm <= stages.start_rho0_mm * (1 + 1e-12))
    assert np.all(problem.is_feasible(stages.solution_q_rad, stages.solution_force_N))
    best = int(np.argmin(stages.solution_rho0_mm))
    np.testing.assert_array_equal(plan.experiments.q_rad, stages.solution_q_rad[best])


def test_ga_history_round_trips_through_plan_json(problems, tmp_path):
    plan = SMALL["hybrid"].plan(problems["geometric"], seed=2)
    back = Plan.read(plan.write(tmp_path / "plan.csv")[0], plan.robot)
    np.testing.assert_array_equal(back.ga_history.best_by_generation,
                                  plan.ga_history.best_by_generation)
    assert back.hybrid_stages is None  # in memory only
