"""The cell's margins against the cell on the day, checked on the truth side: drawn truths placed
in MuJoCo and sagged by their own statics (testbed.truth.true_cell), none of the linearisation the
margins come from (testbed.cell.margins); the sag the margins start from against MuJoCo's statics.

The drawn truths are the campaign's (seeds 0..T-1). Their poses are not independent (one
registration moves every pose's beam), so the tolerances below are binomial ones widened for that,
each stated where it is used; ``python -m testbed.bench margins`` runs the 1,000-truth check.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from kr270 import KR270, on_kr270

from testbed.pose_set import PoseSet
from testbed.robot.wrench import Wrench
from testbed.scenario.cell_spec import CellSpec
from testbed.truth.simulated_robot import SimulatedRobot
from testbed.truth.true_cell import drawn_cell_checks
from testbed.truth.true_robot import TrueRobot

# The cell example's plan as planned before the margins (python -m testbed.campaign --scenario cell
# --m 12, seed 0, without them): its poses sit on the nominal constraints. The committed example
# (results/example-cell) is planned with the margins.
EXAMPLE_PLAN = Path(__file__).resolve().parent / "cell_plan_without_margins.csv"
MARGINED_EXAMPLE = Path(__file__).resolve().parents[1] / "results" / "example-cell" / "plan.csv"
TRUTHS = 50
# Five poses of a plan made with the margins (plan --scenario cell --m 12 --planner hybrid
# --budget 4 --seed 0, rows 1, 2, 4, 6, 11): each sits on its margin, kept with 0.990-0.992.
AT_THE_MARGIN_DEG = np.array([[153.375, -81.772, 121.983, 349.952, 41.018, 349.189],
                              [41.456, -54.813, 23.292, -188.86, -105.844, -327.906],
                              [33.994, -28.06, 8.178, -342.457, 87.203, 225.44],
                              [-126.52, -139.999, -56.813, 4.229, 103.13, -245.893],
                              [57.867, -5.001, -119.759, -222.409, -66.695, 190.231]])
AT_THE_MARGIN_FZ_N = np.array([-1614.768, -44.249, -2650.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def cell():
    scenario = on_kr270("cell")
    example = PoseSet.read_csv(EXAMPLE_PLAN, KR270)
    margined = PoseSet(np.deg2rad(AT_THE_MARGIN_DEG), Wrench.vertical(AT_THE_MARGIN_FZ_N))
    from testbed.planning.feasibility import Feasibility

    feasibility = Feasibility.of(scenario)
    both = PoseSet(np.concatenate([example.q_rad, margined.q_rad]), Wrench.vertical(
        np.concatenate([example.wrench.force_N[:, 2], margined.wrench.force_N[:, 2]])))
    checks = drawn_cell_checks(both, scenario, range(TRUTHS))  # one cell per truth for both
    parts = (np.arange(len(example)), len(example) + np.arange(len(margined)))
    return {"scenario": scenario, "feasibility": feasibility, "example": example,
            "margined": margined,
            "predicted": [feasibility.cell_margins(p.q_rad, p.wrench.force_N, every_pose=True)
                          for p in (example, margined)],
            "truths": [[check.rows(rows) for check in checks] for rows in parts]}


def test_the_sag_the_margins_start_from_is_mujocos_statics_of_the_nominal_arm(cell):
    """The estimator's springs against the truth side's static solve of a nominal robot with the
    same weight, tool and compensator: the same equilibrium to round-off."""
    example = cell["example"]
    predicted = cell["feasibility"].joint_deflection_rad(example.q_rad, example.wrench.force_N)
    nominal = SimulatedRobot.with_cell_loads(TrueRobot.nominal(KR270, gravity=True), KR270)
    solved = nominal.equilibrium(example).qpos_rad - example.q_rad
    assert np.abs(predicted).max() > np.deg2rad(0.1)  # it sags by tenths of a degree
    np.testing.assert_allclose(predicted, solved, rtol=0, atol=1e-12)


def test_the_linearised_spread_of_each_margin_is_the_drawn_truths(cell):
    """σ of C7's acceptance margin (every pose), of C6's (every pose) and of C5's where a pair is
    in range, against the spread of the margins over the drawn truths. The standard deviation of
    50 draws is within ±10 % of the true one (1σ), so ±35 % per pose is 3.5σ."""
    predicted = cell["predicted"][0]
    truths = cell["truths"][0]
    for name, std in (("acceptance_margin_deg", predicted.acceptance_std_deg),
                      ("sight_margin_mm", predicted.sight_std_mm),
                      ("collision_margin_mm", predicted.collision_std_mm)):
        values = np.array([getattr(check, name) for check in truths])
        in_range = (std > 0) & np.all(values < 49.0, axis=0)  # C5: the poses whose pair is near
        assert in_range.sum() >= (2 if name.startswith("collision") else 12), name
        np.testing.assert_allclose(values[:, in_range].std(axis=0, ddof=1), std[in_range],
                                   rtol=0.35, err_msg=name)


def test_the_probabilities_are_the_share_of_truths_that_keep_each_pose(cell):
    """The plan made without margins: 12 poses x 50 truths. Its mean predicted
    probability (0.79) against the share kept: binomial σ of 600 independent draws 0.017; the
    registration shared by a truth's poses about doubles it, so ±0.08 is over 2.3 of those."""
    predicted = cell["predicted"][0].pose_probability
    kept = np.array([check.feasible for check in cell["truths"][0]])
    assert predicted.mean() < 0.9  # the example's plan sits on its constraints
    assert abs(kept.mean() - predicted.mean()) < 0.08
    assert abs(kept.mean(axis=0) - predicted).max() < 0.3  # per pose: 50 draws, σ <= 0.071


def test_poses_planned_with_margins_keep_the_cell_in_the_drawn_truths(cell):
    """Five poses on their margins (each kept with 0.990-0.992 as predicted), 50 truths: 250
    pose-truths, 2.5 failures expected; more than 9 has a binomial probability below 0.001 (the
    shared registration widens it a little), while the unmargined plan's poses lose 20 %."""
    predicted = cell["predicted"][1]
    assert predicted.kept.all() and predicted.pose_probability.max() < 0.993
    failing = sum(int((~check.feasible).sum()) for check in cell["truths"][1])
    assert failing <= 9
    unmargined = sum(int((~check.feasible).sum()) for check in cell["truths"][0])
    assert unmargined > 0.1 * TRUTHS * len(cell["example"])


def test_the_committed_cell_example_is_planned_with_the_margins(cell):
    """results/example-cell: every pose kept with at least the scenario's 0.99 as predicted (its
    1,000 drawn cells: README, 99.87 % of pose-truths kept)."""
    plan = PoseSet.read_csv(MARGINED_EXAMPLE, KR270)
    predicted = cell["feasibility"].cell_margins(plan.q_rad, plan.wrench.force_N, every_pose=True)
    assert predicted.kept.all() and predicted.pose_probability.min() >= 0.99


def test_the_keep_probability_is_a_probability_named_in_the_refusal(tmp_path):
    from testbed.campaign.config import load_config
    from testbed.errors import InputError

    refusal = r"\[cell\] keep_probability = .* must be a probability in \[0.5, 1\); give the"
    for bad in (1.0, 0.4, "0.99", float("nan")):
        with pytest.raises(InputError, match=refusal):
            CellSpec(keep_probability=bad)
    assert CellSpec().keep_probability == 0.99
    config = tmp_path / "c.toml"
    config.write_text("[scenario]\nname = 'cell'\n[cell]\nkeep_probability = 1.2\n")
    with pytest.raises(InputError, match=f"{config}: " + refusal):
        load_config(config)
    config.write_text("[scenario]\nname = 'cell'\n[cell]\nkeep_probability = 0.95\n")
    assert load_config(config).resolved().cell.keep_probability == 0.95


def test_the_penaltys_closed_form_spread_of_the_incidence_is_the_cells(cell):
    """The descent's narrowed half-angle (testbed.planning.acceptance_margin, from the chain's
    Jacobian) against the cell's σ of C7 (MuJoCo and shifted copies of the file), at the example's
    commanded poses: within 3 % (the closed form bounds the lengths' share from above)."""
    from testbed.cell import CellChecker, CellMargins, CellModel
    from testbed.estimator.geometric_jacobian import point_jacobian
    from testbed.planning.acceptance_margin import AcceptanceMargin
    from testbed.planning.objective import _incidence_cosine

    example, feasibility = cell["example"], cell["feasibility"]
    tracker = feasibility.tracker
    margin = AcceptanceMargin.of(KR270, feasibility.spreads, tracker.acceptance_half_angle_deg,
                                 0.99)
    axis, head = np.asarray(tracker.smr_axis), tracker.head_mm
    pose = feasibility.chain.forward(example.q_rad)
    v, w = point_jacobian(pose, "smr")
    dg = []
    cosine = _incidence_cosine(pose, axis, head, v, w, dg)
    beam_mm = np.linalg.norm(head - pose.point("smr"), axis=-1)
    closed = np.arccos(margin.cosine_limit(cosine, -dg[-1], beam_mm))
    closed_std_deg = np.rad2deg(margin.half_angle_rad - closed) / margin.z
    model = CellModel.of(KR270, cell["scenario"])
    with CellChecker(model) as checker:
        exact = CellMargins(model, feasibility.spreads).evaluate(
            example.q_rad, checker.check(example.q_rad), 0.99).acceptance_std_deg
    np.testing.assert_allclose(closed_std_deg, exact, rtol=0.03)
    assert np.all(closed_std_deg >= exact * 0.999)


def test_the_registrations_share_of_c7_is_its_closed_form(cell):
    """With the registration alone (10 mm per axis, 0.5° about each axis), to first order: the
    beam of length L turns by σ_r / L, which is the incidence's σ (its component in the plane of
    beam and axis, over sin θ, is all of it), and the elevation's σ is √(σ_rot² + (σ_r / L)²)."""
    import dataclasses

    from testbed.cell import CellChecker, CellMargins, CellModel, CellSpreads

    scenario, example = cell["scenario"], cell["example"]
    tracker = dataclasses.replace(scenario.tracker, elevation_range_deg=(-60.0, 60.0))
    model = CellModel.build(KR270, scenario.cell, tracker)
    spreads = CellSpreads(registration_std_mm=10.0, registration_std_rad=float(np.deg2rad(0.5)))
    with CellChecker(model) as checker:
        margins = CellMargins(model, spreads).evaluate(example.q_rad,
                                                       checker.check(example.q_rad), 0.99)
    pose = cell["feasibility"].chain.forward(example.q_rad)
    turn_deg = np.rad2deg(10.0 / np.linalg.norm(tracker.head_mm - pose.point("smr"), axis=1))
    # each error is taken at one σ, not infinitesimally: second order, (σ_r / L) / tan θ ~ 0.5 %
    np.testing.assert_allclose(margins.acceptance_std_deg, turn_deg, rtol=1e-2)
    np.testing.assert_allclose(margins.elevation_std_deg, np.hypot(0.5, turn_deg), rtol=1e-2)
