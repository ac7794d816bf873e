"""One way per job: one sampler and one ρ0, one seed scheme, one table writer, the campaign's
options applied once, and ``--quick`` for every planner.

References: the estimator's own Jacobian (``EstimatorModel.predict_with_jacobian``) for the
objective's ρ0; the campaign's files for what an experiment draws from the same seed; the report
written without a ``tabulate`` module for the one written with one.
"""

from __future__ import annotations

import json
import shutil
import sys
import types

import numpy as np
import pandas as pd
import pytest

from testbed.campaign.__main__ import main as campaign_main
from testbed.campaign.folder import CampaignFolder
from testbed.campaign.run import Campaign
from testbed.criteria.rho0 import rho0_mm
from testbed.errors import InputError
from testbed.estimator.arm_weight import ArmWeight
from testbed.estimator.estimator_model import EstimatorModel
from testbed.estimator.weighting import criterion_sigma_mm, whiten, whitening_at
from testbed.planning.objective import Objective
from testbed.planning.planners import PLANNERS, Repetition
from testbed.planning.problem import PlanningProblem
from testbed.planning.random_plans import MIN_FORCE_N, best_random_plan, random_plans
from testbed.pose_set import PoseSet
from testbed.resolution import resolve
from testbed.robot.robot_model import KR270_MJCF, load_robot
from testbed.robot.wrench import Wrench

M, PLANS, SEED = 12, 10, 7
QUICK = ["--quick", "--scenario", "geometric", "--m", "6", "--trials", "2", "--seed", "5",
         "--workers", "1", "--no-render", "--no-export"]


def _estimators_rho0(scenario, q_rad, force_N, robot):
    """ρ0 [mm] of plans from the estimator's exact Jacobian at nominal, whitened at the nominal SMR."""
    model = EstimatorModel.nominal(scenario.parameters, robot,
                                   weight=ArmWeight.of(scenario.model, robot))
    zero = np.zeros(len(model.parameters))
    nominal, plan_b = model.predict_with_jacobian(zero, q_rad, Wrench(force_N, np.zeros_like(force_N)))
    test = scenario.test_wrench
    _, test_b = model.predict_with_jacobian(zero, scenario.test_pose_rad[None],
                                            Wrench(test.force_N[None], np.zeros((1, 3))))
    weights = whitening_at(scenario.noise, nominal - scenario.tracker.head_mm)
    return rho0_mm(whiten(plan_b, weights), test_b, criterion_sigma_mm(scenario.noise))


@pytest.mark.parametrize("name", ["geometric", "elastostatic", "combined", "cell"])
def test_random_plans_are_the_planners_draws_and_their_rho0_the_estimators(name, robot):
    scenario = resolve(name, robot)
    q, force = random_plans(scenario, M, PLANS, np.random.default_rng(SEED))
    problem = PlanningProblem(scenario, M, min_force_N=MIN_FORCE_N if scenario.loaded else 0.0)
    drawn_q, drawn_f = problem.sample_experiments(np.random.default_rng(SEED), PLANS * M)
    np.testing.assert_array_equal(q, drawn_q.reshape(q.shape))
    np.testing.assert_array_equal(force, problem.force_vectors(drawn_f).reshape(force.shape))
    loads = -force[..., 2]
    assert problem.is_feasible(q, loads).all() and np.all(force[..., :2] == 0)
    assert np.all((loads == 0) | (loads >= MIN_FORCE_N)) and (loads.any() == scenario.loaded)

    reference = _estimators_rho0(scenario, q, force, robot)
    assert np.all(np.isfinite(reference))
    np.testing.assert_allclose(Objective(problem).rho0_mm(q, loads), reference, rtol=1e-12)
    best = best_random_plan(scenario, M, np.random.default_rng(SEED), draws=PLANS)
    np.testing.assert_array_equal(best.q_rad, q[np.argmin(reference)])
    np.testing.assert_array_equal(best.wrench.force_N, force[np.argmin(reference)])


@pytest.fixture(scope="module")
def quick_campaign(tmp_path_factory):
    """``python -m testbed.campaign --quick ... ARGS``, run once per ARGS; its folder. Without the
    report, whose figures take nine tenths of such a campaign's time and which no test here reads."""
    done = {}

    def run(*args: str):
        if args not in done:
            out = tmp_path_factory.mktemp("quick")
            with pytest.MonkeyPatch.context() as patch:
                patch.setattr(Campaign, "_report", lambda self, summary: None)
                assert campaign_main([*QUICK, *args, "--out", str(out)]) == 0
            done[args] = out
        return done[args]

    return run


def _recorded_settings(folder) -> dict:
    return json.loads((folder / "plan.json").read_text(encoding="utf-8"))["settings"]


@pytest.mark.parametrize("name", [n for n, cls in PLANNERS.items() if cls is not Repetition])
def test_quick_runs_every_planner_at_its_quick_budget(quick_campaign, name):
    quick = PLANNERS[name]().quick()
    assert quick != PLANNERS[name]()
    assert _recorded_settings(quick_campaign("--planner", name)) == quick.settings()


def test_quick_repetition_plans_its_poses_at_the_inner_planners_quick_budget(quick_campaign):
    folder = quick_campaign("--planner", "genetic", "--repeat", "2")
    expected = Repetition(2, PLANNERS["genetic"]()).quick()
    assert expected.inner == PLANNERS["genetic"]().quick()
    assert _recorded_settings(folder) == expected.settings()


def test_a_setting_the_configuration_gives_wins_over_the_quick_budget(tmp_path, monkeypatch):
    config = tmp_path / "hybrid.toml"
    config.write_text('[plan]\nplanner = "hybrid"\n[plan.settings]\nruns = 2\n'
                      '[plan.settings.descent]\nstep_rad = 0.005\n')
    out = tmp_path / "out"
    monkeypatch.setattr(Campaign, "_report", lambda self, summary: None)  # as quick_campaign
    assert campaign_main([*QUICK, "--config", str(config), "--out", str(out)]) == 0
    settings = _recorded_settings(out)
    quick = PLANNERS["hybrid"]().quick()
    assert settings["runs"] == 2 and settings["descent"]["step_rad"] == 0.005
    assert settings["descent"]["iterations"] == quick.descent.iterations  # the rest stays quick
    assert settings["evolution"] == quick.settings()["evolution"]


def test_an_experiment_draws_the_campaigns_truth_plan_and_trials_from_the_same_seed(
        quick_campaign, tmp_path):
    from experiments.common import draw_truth, make_options, monte_carlo, paper_planner

    folder = quick_campaign("--planner", "random")  # --seed 5
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    scenario = resolve("geometric", load_robot(KR270_MJCF))
    options = make_options(quick=True, out=tmp_path / "paper", workers=1, seed=5, trials=2)

    simulated = draw_truth(scenario, options.seed)
    simulated.truth.write_json(tmp_path / "truth.json")
    assert (tmp_path / "truth.json").read_text() == (folder / "truth.json").read_text()
    plan = paper_planner("random", options.quick).plan(PlanningProblem(scenario, 6),
                                                       options.planner_seed)
    plan.write(tmp_path / "plan.csv")
    assert (tmp_path / "plan.csv").read_bytes() == (folder / "plan.csv").read_bytes()
    checked = monte_carlo(PoseSet.read_csv(folder / "plan.csv", scenario.robot), scenario, simulated, options)
    assert checked["mc_rho0_mm"] == pytest.approx(summary["rho0_empirical_mm"], rel=1e-12)


def test_a_campaign_builds_its_planner_once(tmp_path, monkeypatch):
    from testbed.campaign import run
    from testbed.campaign.config import load_config, merge

    built = []
    real = run.build_planner
    monkeypatch.setattr(run, "build_planner", lambda *args: built.append(args) or real(*args))
    config = merge(load_config(None, "geometric"), {"plan": {"repeat": 2}})
    campaign = Campaign(config, CampaignFolder(tmp_path / "c"))
    assert len(built) == 1 and isinstance(campaign.planner, Repetition)


def test_run_options_reach_the_configuration_and_a_resume_takes_them_over_the_saved_ones(
        quick_campaign):
    folder = quick_campaign("--planner", "random")
    saved = (folder / "config.toml").read_text(encoding="utf-8")
    assert "workers = 1" in saved and "render = false" in saved  # --workers 1 --no-render
    resumed = Campaign.from_folder(CampaignFolder(folder), {"workers": 2, "render": True})
    assert (resumed.config.run.workers, resumed.config.run.render, resumed.dask) == (2, True, None)
    assert resumed.config.run.seed == Campaign.from_folder(CampaignFolder(folder)).config.run.seed
    assert (folder / "config.toml").read_text(encoding="utf-8") == saved
    with pytest.raises(InputError, match=r"command line: \[run\] workers"):
        Campaign.from_folder(CampaignFolder(folder), {"workers": -1})


def test_reports_are_the_same_whether_or_not_tabulate_is_installed(tmp_path, monkeypatch):
    from experiments.common import RESULTS
    from experiments.report import build_paper_report
    from testbed.campaign.config import load_config
    from testbed.campaign.report import report_inputs, write_report
    from testbed.robot.robot_model import load_robot

    example = RESULTS.parent / "example-geometric"
    config = load_config(example / "config.toml")
    robot = load_robot(config.robot.path)
    summary = json.loads((example / "summary.json").read_text(encoding="utf-8"))

    def report(name: str) -> str:
        folder = tmp_path / name
        shutil.copytree(example, folder)
        write_report(report_inputs(CampaignFolder(folder), summary, resolve(config.scenario, robot)),
                     folder)
        return (folder / "report.md").read_text(encoding="utf-8")

    without = report("without")

    def to_markdown(*args, **kwargs):
        raise AssertionError("a report table went through pandas' to_markdown (tabulate's layout)")

    monkeypatch.setitem(sys.modules, "tabulate", types.ModuleType("tabulate"))
    monkeypatch.setattr(pd.DataFrame, "to_markdown", to_markdown)
    assert report("with") == without
    assert "\n|---|---|\n" in without
    assert build_paper_report(RESULTS) == (RESULTS / "REPORT.md").read_text(encoding="utf-8")
