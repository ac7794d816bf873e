"""The experiments at --quick budgets, the report built from their tables, and its verdicts."""

from __future__ import annotations

import shutil

import numpy as np
import pandas as pd
import pytest

from experiments import report
from experiments.__main__ import EXPERIMENTS
from experiments.__main__ import main as run_all
from experiments.claims import FAILS, HOLDS, PARTLY, claims
from experiments.common import RESULTS, markdown_table
from testbed.wu2013 import WU2013_RHO0, seconds

TABLES = {
    "table1_efficiency": ("table1_rho0", "table2_wall_time", "table3_all_cores"),
    "table4_repetition": ("table4_repetition",),
    "figure1_ga": ("figure1_ga",),
    "figure2_hybrid": ("figure2_hybrid",),
    "criteria_comparison": ("criteria_comparison",),
    "unmodelled_errors": ("unmodelled_errors",),
    "frames_and_tracker": ("frames_and_tracker",),
    "real_style": ("real-style/real_style",),  # in its own subfolder (FOLDER)
    "cell_constraints": ("cell_constraints", "cell_constraints_poses", "cell_criteria"),
    "peer_figaroh": ("peer_figaroh_parameters", "peer_figaroh_plans"),  # with FIGAROH installed
}


@pytest.fixture(scope="module")
def quick(quick_experiments):
    """Every experiment once at --quick budgets, with 2 workers (``python -m experiments``, started
    beside the rest of the suite: tests/conftest.py)."""
    return quick_experiments


def table(out, name):
    return pd.read_csv(out / f"{name}.csv")


@pytest.mark.parametrize("experiment", EXPERIMENTS)
def test_each_experiment_writes_a_csv_and_a_markdown_table(quick, experiment):
    import json

    skipped = json.loads((quick / "runtime.json").read_text(encoding="utf-8")).get("skipped", {})
    if experiment in skipped:  # an optional peer that is not installed: its message, no table
        assert "pip install --no-deps figaroh==1.0.2" in skipped[experiment]
        assert not any((quick / f"{name}.csv").exists() for name in TABLES[experiment])
        return
    for name in TABLES[experiment]:
        frame = table(quick, name)
        assert len(frame) > 0
        assert (quick / f"{name}.md").read_text(encoding="utf-8").count("\n|") >= len(frame)


def test_runner_records_every_experiment_time_and_writes_figures_and_report(quick):
    import json

    runtime = json.loads((quick / "runtime.json").read_text(encoding="utf-8"))
    assert set(runtime["experiments_s"]) == set(EXPERIMENTS)
    assert runtime["total_s"] >= sum(runtime["experiments_s"].values()) - 1.0
    for png in ("figure1_ga.png", "figure2_hybrid.png"):
        assert (quick / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (quick / "REPORT.md").is_file()  # its text: the committed-report test below


def test_rerunning_one_experiment_keeps_the_other_records(quick, tmp_path):
    import json

    out = tmp_path / "again"
    shutil.copytree(quick, out)
    before = json.loads((out / "runtime.json").read_text(encoding="utf-8"))
    assert run_all(["--quick", "--out", str(out), "--workers", "2", "--only", "figure1_ga"]) == 0
    after = json.loads((out / "runtime.json").read_text(encoding="utf-8"))
    assert list(after["experiments_s"]) == list(EXPERIMENTS)
    unchanged = [n for n in EXPERIMENTS if n != "figure1_ga"]
    assert all(after["experiments_s"][n] == before["experiments_s"][n] for n in unchanged)
    assert after["total_s"] == pytest.approx(sum(after["experiments_s"].values()), abs=0.05)


def test_serial_and_parallel_searches_give_identical_plans(quick):
    t3 = table(quick, "table3_all_cores")
    assert t3["identical_plans"].all()
    assert (t3["workers"] == 2).all()


def test_table1_spread_is_ordered_and_monte_carlo_agrees_with_rho0(quick):
    t1 = table(quick, "table1_rho0")
    assert (t1.rho0_min_mm <= t1.rho0_mean_mm).all() and (t1.rho0_mean_mm <= t1.rho0_max_mm).all()
    # 50 trials: the RMS of a chi-square with >= 50 degrees of freedom is within ~35 % of its mean
    assert t1.mc_ratio.between(0.65, 1.35).all()
    assert (t1.groupby("m").gap_to_best.min() == 0).all()


def test_repeated_plans_scale_as_one_over_root_k(quick):
    t4 = table(quick, "table4_repetition").set_index("factorization")
    np.testing.assert_allclose(t4.rho0_m0_mm, t4.rho0_mm * np.sqrt(t4.k), rtol=1e-12)
    # 3x4 and 3x2 repeat the same 3-pose plan (same seed), so rho0 differs by sqrt(2) exactly
    np.testing.assert_allclose(t4.loc["3x2", "rho0_mm"], t4.loc["3x4", "rho0_mm"] * np.sqrt(2),
                               rtol=1e-9)
    assert (t4.loc[t4.k == 1, "gap_to_mx1"] == 0).all()


def test_figure1_best_so_far_is_the_running_minimum_of_the_runs(quick):
    runs = table(quick, "figure1_ga")
    np.testing.assert_array_equal(runs.best_so_far_mm, runs.rho0_mm.cummin())
    assert runs.finish_time_s.is_monotonic_increasing


def test_figure1_generations_never_rise_and_end_at_each_runs_result(quick):
    curves = table(quick, "figure1_ga_generations").pivot(index="generation", columns="run",
                                                          values="best_rho0_mm")
    assert list(curves.index) == list(range(21))  # the initial population and 20 generations
    assert (curves.diff().iloc[1:] <= 0).all().all()
    runs = table(quick, "figure1_ga").set_index("run")
    np.testing.assert_array_equal(curves.iloc[-1], runs.rho0_mm.loc[curves.columns])


def test_figure2_plan_is_the_best_solution_and_only_improves_its_starts(quick):
    starts = table(quick, "figure2_hybrid")
    assert (starts.final_rho0_mm <= starts.ga_rho0_mm * (1 + 1e-12)).all()
    assert starts.ga_rho0_mm.is_monotonic_increasing  # best GA result first
    assert "| yes |" in (quick / "figure2_hybrid.md").read_text(encoding="utf-8")


def test_unmodelled_errors_leave_rho0_unchanged_and_add_bias(quick):
    frame = table(quick, "unmodelled_errors")
    plans = frame.groupby(["scenario", "model_gravity", "model_masses", "criterion"])
    assert (plans.rho0_mm.nunique() == 1).all()
    # the Monte-Carlo check predicts with the model the plan was made for
    np.testing.assert_allclose(frame.mc_rho0_mm / frame.mc_ratio, frame.rho0_mm, rtol=1e-9)
    keys = ["scenario", "model_gravity", "model_masses", "criterion"]
    modelled = frame[frame.truth == "as modelled"].set_index(keys)
    both = frame[frame.truth == "both"].set_index(keys)
    assert len(both) == 6
    assert (both.mc_bias_mm > 3 * modelled.mc_bias_mm.loc[both.index]).all()


def test_unmodelled_errors_study_every_truth_with_either_model(quick):
    from experiments.unmodelled_errors import PLANS, STUDIES

    frame = table(quick, "unmodelled_errors")
    assert list(zip(frame.scenario, frame.model_gravity, frame.model_masses, frame.criterion,
                    frame.truth, strict=True)) == [(s, w, a, c, t) for s, w, truths, a in STUDIES
                                                   for c, _ in PLANS for t in truths]
    assert frame.mc_note.isna().all()
    weighs = frame.model_gravity.astype(bool)
    # a plan is made for its model: the weight changes B, and so the plan and its rho0
    assert not set(frame[weighs].rho0_mm) & set(frame[~weighs].rho0_mm)
    modelled = frame[weighs & (frame.truth == "as modelled")]
    assert modelled.mc_ratio.between(0.65, 1.35).all()  # 50 trials, as for Table 1
    assert (modelled.mc_rho0_mm < 0.1 * modelled.mc_uncalibrated_mm).all()
    ignored = frame[~weighs & (frame.truth == "gravity") & (frame.scenario != "geometric")]
    assert len(ignored) == 6 and (ignored.mc_ratio > 10).all()  # far outside any noise
    masses = frame[weighs & frame.truth.str.startswith("masses")]
    assumed = masses[masses.model_masses == "assumed"]
    assert len(assumed) == 12 and (assumed.mc_ratio > 2).all()
    assert (assumed.mc_vs_as_modelled > 1).all()
    # with the weight's sag beyond the nominal masses identified, the masses' error is calibrated
    identified = masses[masses.model_masses == "identified"]
    assert len(identified) == 12 and identified.mc_ratio.between(0.65, 1.35).all()
    assert (identified.mc_rho0_mm < 0.2 * identified.mc_uncalibrated_mm).all()  # m = 6: 0.12
    assert (frame[frame.truth == "as modelled"].mc_vs_as_modelled == 0).all()


def test_gravity_verdicts_follow_the_monte_carlo_errors(quick, tmp_path):
    def set_ratios(modelled, masses):
        def change(frame):
            weighs = frame.model_gravity.astype(bool)
            rows = weighs & (frame.truth == "as modelled")
            frame.loc[rows, "mc_rho0_mm"] = modelled * frame.loc[rows, "rho0_mm"]
            frame.loc[rows, "mc_ratio"] = modelled
            frame.loc[rows, "mc_inside"] = modelled == 1.0
            off = weighs & frame.truth.str.startswith("masses")
            frame.loc[off, "mc_ratio"] = masses
            frame.loc[off, "mc_rho0_mm"] = masses * frame.loc[off, "rho0_mm"]
            frame.loc[off, "mc_inside"] = masses == 1.0
        return change

    gravity = "(beyond the paper) With the arm's weight in the model"
    masses = "(beyond the paper) ρ0 still predicts the error when the truth's masses"
    fitted = "(beyond the paper) With the weight's sag beyond the nominal masses identified"
    exact = _altered(quick, tmp_path / "a", "unmodelled_errors", set_ratios(1.0, 1.0))
    assert [_verdict(exact, c) for c in (gravity, masses, fitted)] == [HOLDS] * 3
    outside = _altered(quick, tmp_path / "b", "unmodelled_errors", set_ratios(1.05, 1.05))
    assert [_verdict(outside, c) for c in (gravity, masses, fitted)] == [PARTLY, HOLDS, PARTLY]
    far = _altered(quick, tmp_path / "d", "unmodelled_errors", set_ratios(1.05, 1.5))
    assert [_verdict(far, c) for c in (gravity, masses, fitted)] == [PARTLY, PARTLY, FAILS]
    off = _altered(quick, tmp_path / "c", "unmodelled_errors", set_ratios(1.5, 3.0))
    assert [_verdict(off, c) for c in (gravity, masses, fitted)] == [FAILS] * 3


def test_real_chain_judges_both_plans_by_the_cells_rho0_and_monte_carlo(quick):
    frame = table(quick, "frames_and_tracker")
    assert list(frame.planned_for) == ["paper assumptions", "real chain"]
    assert list(frame.planning_scenario) == ["cell_paper_assumptions", "cell"]
    assert frame.m.nunique() == 1 and frame.mc_note.isna().all()
    # each plan's own criterion is the one it was planned by; the planner's rho0 and the
    # objective's agree, and the Monte-Carlo setup's weighted prediction is the objective's
    paper, chain = frame.iloc[0], frame.iloc[1]
    assert paper.rho0_planned_mm == pytest.approx(paper.rho0_paper_mm, rel=1e-9)
    assert chain.rho0_planned_mm == pytest.approx(chain.rho0_mm, rel=1e-9)
    np.testing.assert_allclose(frame.mc_rho0_mm / frame.mc_ratio, frame.rho0_mm, rtol=1e-9)
    # each plan is the better one by the criterion it was planned for
    assert chain.rho0_mm < paper.rho0_mm and paper.rho0_paper_mm < chain.rho0_paper_mm
    assert frame.mc_ratio.between(0.65, 1.35).all()  # 50 trials, as for Table 1
    np.testing.assert_allclose(frame.chain_ratio, frame.rho0_mm / frame.rho0_paper_mm)
    assert paper.mc_vs_paper_plan == 0 and paper.rho0_vs_paper_plan == 0


def test_real_chain_verdict_follows_the_monte_carlo_errors(quick, tmp_path):
    def paper_plan_wins(frame):
        chain = frame.planned_for == "real chain"
        frame.loc[chain, ["mc_rho0_mm", "mc_ci_low_mm", "mc_ci_high_mm"]] = 1.0

    assert _verdict(_altered(quick, tmp_path / "a", "frames_and_tracker", lambda f: None),
                    "(beyond the paper) Planning for the real chain") in (HOLDS, PARTLY)
    assert _verdict(_altered(quick, tmp_path / "b", "frames_and_tracker", paper_plan_wins),
                    "(beyond the paper) Planning for the real chain") == FAILS


def test_rerunning_an_experiment_reproduces_its_table_timings_aside(quick, tmp_path):
    from experiments.table4_repetition import main

    assert main(["--quick", "--out", str(tmp_path), "--workers", "1"]) == 0
    timing = ["wall_time_s", "workers"]
    pd.testing.assert_frame_equal(table(tmp_path, "table4_repetition").drop(columns=timing),
                                  table(quick, "table4_repetition").drop(columns=timing))


def test_committed_report_is_the_one_built_from_the_committed_tables():
    committed = (RESULTS / "REPORT.md").read_text(encoding="utf-8")
    assert committed == report.build_paper_report(RESULTS), (
        "results/paper/REPORT.md drifted from its CSVs: run python -m experiments.report")


def _altered(quick, tmp_path, name, change):
    out = tmp_path / "altered"
    shutil.copytree(quick, out)
    frame = table(out, name)
    change(frame)
    frame.to_csv(out / f"{name}.csv", index=False)
    return {c.claim: c.verdict for c in claims(report.load(out))}


def _verdict(verdicts, start):
    return next(v for k, v in verdicts.items() if k.startswith(start))


def test_3x4_verdict_follows_the_table(quick, tmp_path):
    def set_gap(gap):
        def change(t4):
            full = t4.loc[t4.factorization == "12x1", "rho0_mm"].iloc[0]
            t4.loc[t4.factorization == "3x4", "rho0_mm"] = full * (1 + gap)
        return change

    assert _verdict(_altered(quick, tmp_path / "a", "table4_repetition", set_gap(0.06)),
                    "3×4") == HOLDS
    assert _verdict(_altered(quick, tmp_path / "b", "table4_repetition", set_gap(0.20)),
                    "3×4") == PARTLY
    assert _verdict(_altered(quick, tmp_path / "c", "table4_repetition", set_gap(-0.01)),
                    "3×4") == FAILS


def test_central_claim_verdict_follows_the_monte_carlo_errors(quick, tmp_path):
    def rival_wins(frame):
        rho0 = frame.criterion == "rho0"
        for scenario in frame.scenario.unique():
            here = frame.scenario == scenario
            best = frame.loc[here & rho0, "mc_rho0_mm"].min()
            frame.loc[here & ~rho0, "mc_rho0_mm"] = 0.5 * best

    verdicts = claims(report.load(quick))
    central = next(c for c in verdicts if c.claim.startswith("The test-pose criterion"))
    altered = _altered(quick, tmp_path, "criteria_comparison", rival_wins)
    assert central.verdict in (HOLDS, PARTLY)
    assert _verdict(altered, "The test-pose criterion") == FAILS


def test_quick_run_refuses_to_overwrite_the_committed_results(capsys):
    assert run_all(["--quick"]) == 2
    assert "--out" in capsys.readouterr().err


def test_wu2013_numbers_are_shared_with_the_planner_bench():
    from testbed.bench import planners

    assert planners.WU2013_RHO0 is WU2013_RHO0
    assert seconds("1.6h") == pytest.approx(5760.0) and seconds("41s") == 41.0
    assert seconds("1.7min") == pytest.approx(102.0)


def test_markdown_table_shows_nan_as_a_dash_and_flags_as_yes_no():
    text = markdown_table(pd.DataFrame({"a": [np.nan, 0.012345], "b": [True, False]}))
    assert text.splitlines()[2:] == ["| – | yes |", "| 0.01235 | no |"]


def test_cell_plans_keep_every_pose_in_the_cell_and_the_counts_are_the_poses(quick):
    from testbed.cell import CellChecker, CellModel
    from testbed.robot.robot_model import load_robot
    from testbed.scenario import get_scenario

    frame, poses = table(quick, "cell_constraints"), table(quick, "cell_constraints_poses")
    assert list(frame.planned_in) == ["paper constraints", "cell"] and frame.mc_note.isna().all()
    paper, cell = frame.iloc[0], frame.iloc[1]
    assert cell.infeasible_poses == 0 and paper.infeasible_poses > 0
    assert cell.rho0_mm > paper.rho0_mm  # the cell only takes poses away
    # the counts are the pose table's, and the pose table is the checker's verdict on its joints
    q_rad = np.deg2rad(poses.filter(regex=r"^q\d_deg$").to_numpy())
    with CellChecker(CellModel.of(load_robot(), get_scenario("cell"))) as checker:
        check = checker.check(q_rad)
    np.testing.assert_array_equal(check.feasible, poses.feasible)
    np.testing.assert_allclose(check.collision_margin_mm, poses.c5_collision_margin_mm, atol=1e-6)
    refused = poses.groupby("planned_in", sort=False)
    assert list(refused.feasible.apply(lambda f: int((~f).sum()))) == list(frame.infeasible_poses)
    assert list(refused.c5_collision_margin_mm.apply(lambda v: int((v < 0).sum()))) == list(
        frame.c5_failing)
    assert (poses.failures.notna() == ~poses.feasible).all()
    np.testing.assert_allclose(frame.mc_rho0_mm / frame.mc_ratio, frame.rho0_mm, rtol=1e-9)
    np.testing.assert_allclose(frame.rho0_vs_paper, frame.rho0_mm / paper.rho0_mm - 1.0)


def test_cell_criteria_plans_keep_the_cell_and_include_the_hybrids_rho0_plan(quick):
    criteria = table(quick, "cell_criteria")
    assert (criteria.infeasible_poses == 0).all() and criteria.mc_note.isna().all()
    hybrid = criteria[criteria.planner == "hybrid"]
    cell = table(quick, "cell_constraints").query("planned_in == 'cell'")
    assert list(hybrid.rho0_mm) == list(cell.rho0_mm) and list(hybrid.criterion) == ["rho0"]
    assert criteria.mc_ratio.between(0.65, 1.35).all()  # 50 trials, as for Table 1


def test_cell_verdict_follows_the_monte_carlo_errors(quick, tmp_path):
    def set_rival(factor):
        def change(frame):
            ours = frame.loc[frame.criterion == "rho0", "mc_rho0_mm"].min()
            others = frame.criterion != "rho0"
            frame.loc[others, "mc_rho0_mm"] = factor * ours
            frame.loc[others, "mc_ci_low_mm"] = factor * ours * 0.99
        return change

    claim = "(beyond the paper) In the work cell"
    assert _verdict(_altered(quick, tmp_path / "a", "cell_criteria", set_rival(0.5)),
                    claim) == FAILS
    assert _verdict(_altered(quick, tmp_path / "b", "cell_criteria", set_rival(10.0)),
                    claim) == HOLDS
    assert _verdict(_altered(quick, tmp_path / "c", "cell_criteria", set_rival(1.0001)),
                    claim) == PARTLY
