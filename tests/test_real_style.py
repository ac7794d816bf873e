"""The real-style campaign (issue 20, item 10): the truth's errors the model lacks, the experiment's
quick run end to end, and the committed results/real-style against their own tables.

References: the transmission error against MuJoCo simulating the same robot commanded at
q + e(q) by hand; the truth file read back bit for bit; the experiment's files against the
poses it was told to write (controller angles: FANUC's J3 does not move in the J2 sweep); the
normalised held-out RMS against the range its sampling spread allows (below).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pandas as pd
import pytest

from experiments import real_style
from testbed.errors import InputError
from testbed.pose_set import PoseSet
from testbed.robot.robot_model import load_robot
from testbed.scenario import TruthSpec
from testbed.truth.simulated_robot import SimulatedRobot
from testbed.truth.transmission_error import ARCSEC_RAD, ORDERS, TransmissionError
from testbed.truth.true_robot import TrueRobot

COMMITTED = real_style.RESULTS


@pytest.fixture(scope="module")
def fanuc():
    from robot_files import ASSET_ARMS

    return load_robot(ASSET_ARMS["fanuc"])


def test_transmission_error_is_the_robot_commanded_off_by_its_harmonics(fanuc, rng):
    spec = TruthSpec(deviating="geometric", gravity=True, transmission_error_arcsec=8.0)
    truth = TrueRobot.draw(np.random.default_rng(5), spec, fanuc)
    error = truth.transmission_error
    assert error.orders == ORDERS and error.sine_rad.shape == (6, 3)
    q = fanuc.random_configurations(rng, 6) * 0.5
    by_hand = np.zeros_like(q)
    for h, order in enumerate(ORDERS):
        by_hand += error.sine_rad[:, h] * np.sin(order * q) + error.cosine_rad[:, h] * np.cos(order * q)
    np.testing.assert_allclose(error.angle_error_rad(q), by_hand, rtol=0, atol=1e-18)
    assert 1.0 < np.median(np.abs(by_hand)) / ARCSEC_RAD < 40.0  # a few arc-seconds
    without = dataclasses.replace(truth, transmission_error=None)
    moved = SimulatedRobot.with_cell_loads(truth, fanuc).smr_positions_mm(PoseSet.unloaded(q))
    commanded = SimulatedRobot.with_cell_loads(without, fanuc).smr_positions_mm(
        PoseSet.unloaded(q + by_hand))
    np.testing.assert_allclose(moved, commanded, rtol=0, atol=1e-9)
    assert np.linalg.norm(moved - SimulatedRobot.with_cell_loads(without, fanuc).smr_positions_mm(
        PoseSet.unloaded(q)), axis=1).max() > 0.01  # arc-seconds at two metres: hundredths of a mm


def test_new_truth_errors_are_drawn_last_and_read_back_bit_for_bit(fanuc, tmp_path):
    plain = TruthSpec(deviating="geometric", gravity=True, registration_std_mm=10.0)
    erring = dataclasses.replace(plain, mass_scale=1.1, transmission_error_arcsec=3.0)
    a = TrueRobot.draw(np.random.default_rng(7), plain, fanuc, tracker=_tracker())
    b = TrueRobot.draw(np.random.default_rng(7), erring, fanuc, tracker=_tracker())
    np.testing.assert_array_equal(a.deviation.values, b.deviation.values)
    assert a.tracker.to_dict() == b.tracker.to_dict()
    assert "mass_scale" not in a.to_dict() and "transmission_error" not in a.to_dict()
    b.write_json(tmp_path / "truth.json")
    back = TrueRobot.read_json(tmp_path / "truth.json", fanuc)
    assert back.mass_scale == 1.1
    np.testing.assert_array_equal(back.transmission_error.sine_rad, b.transmission_error.sine_rad)
    np.testing.assert_array_equal(back.transmission_error.cosine_rad,
                                  b.transmission_error.cosine_rad)


def test_mass_scale_and_transmission_settings_refuse_what_cannot_be(fanuc):
    with pytest.raises(InputError, match=r"\[truth\] mass_scale .* gravity = true"):
        TruthSpec(mass_scale=1.1)
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(InputError, match=r"\[truth\] mass_scale"):
            TruthSpec(gravity=True, mass_scale=bad)
    with pytest.raises(InputError, match=r"\[truth\] transmission_error_arcsec"):
        TruthSpec(transmission_error_arcsec=-1.0)
    with pytest.raises(InputError, match="joints"):
        TransmissionError.from_dict({"orders_per_rev": [1], "sine_rad": [[0.0]],
                                     "cosine_rad": [[0.0]]}, fanuc.n_joints, "truth.json")


def _folds_with_inflation(rng, inflation: float, n_folds: int = 6, rows: int = 400):
    """Held-out folds whose residuals have the covariance noise + inflation · estimate, each
    C_i as a fit would predict it (noise + estimate), from a scaled fit."""
    from testbed.estimator.holdout import HoldoutResiduals

    parts = []
    for f in range(n_folds):
        noise = np.broadcast_to(np.eye(3) * 0.04**2, (rows, 3, 3))
        lever = rng.uniform(0.5, 2.0, (rows, 3, 1)) * rng.standard_normal((rows, 3, 2)) * 0.01
        estimate = lever @ np.swapaxes(lever, 1, 2)
        truth = noise + inflation * estimate
        residuals = np.einsum("nij,nj->ni", np.linalg.cholesky(truth),
                              rng.standard_normal((rows, 3)))
        parts.append(HoldoutResiduals(np.arange(rows), PoseSet.unloaded(np.zeros((rows, 6))),
                                      residuals, noise + estimate, label=f"fold {f}",
                                      noise_scale=4.0, estimate_covariance_mm2=estimate,
                                      basis="scaled"))
    return tuple(parts)


@pytest.mark.parametrize("inflation", [1.0, 9.0])
def test_inflation_from_the_other_folds_finds_the_design_effect_the_residuals_have(rng, inflation):
    """Residuals drawn with the estimate's part λ² times what the fits say: each fold's λ² from
    the other five (2000 rows, 6000 coordinates) is λ² within its Monte-Carlo spread, and the
    inflated normalised RMS is 1 within its chi-squared interval; λ² = 1 stays 1 (never below)."""
    from testbed.estimator.holdout import CrossValidation

    checked = CrossValidation("test", _folds_with_inflation(rng, inflation), (), 2400)
    factors = np.array(checked.inflations)
    assert np.all(factors >= 1.0)
    if inflation == 1.0:
        assert np.all(factors < 1.2)
    else:
        np.testing.assert_allclose(factors, inflation, rtol=0.15)
        assert checked.pooled.normalised_rms > 1.4  # without it: the estimate's error understated
    low, high = checked.inflated.interval
    assert low - 0.02 <= checked.inflated.normalised_rms <= high + 0.02
    stated = dataclasses.replace(checked, fitted=tuple(dataclasses.replace(p, basis="stated")
                                                       for p in checked.fitted))
    assert stated.inflations is None and stated.inflated is None  # the noise itself is missing


def _tracker():
    from testbed.scenario.tracker import TrackerSpec

    return TrackerSpec(frame="tracker")


# The quick run's normalised RMS: the errors of one pose's three SMRs and three coordinates share
# its gear errors, so the independent samples are about the held-out poses (n = 19 at the quick
# size: 3 sweeps of 3 and 10 random), and the RMS of n unit-variance samples spreads by
# 1/sqrt(2 n) = 0.16; four of those about 1, [0.35, 1.65], is the range a correct error model
# keeps, where the stated sigma's RMS is σ̂/σ, about 5, times larger.
QUICK_POSES = real_style.QUICK.axes * real_style.QUICK.sweep + real_style.QUICK.general
QUICK_RANGE = (1 - 4 / math.sqrt(2 * QUICK_POSES), 1 + 4 / math.sqrt(2 * QUICK_POSES))


@pytest.fixture(scope="module")
def quick(quick_experiments):
    """The quick run of ``python -m experiments`` (started beside the suite: tests/conftest.py)
    writes the real-style dataset into its subfolder."""
    return quick_experiments / real_style.FOLDER


def test_quick_run_writes_a_session_in_controller_angles_with_three_smrs(quick):
    robot = load_robot(quick / real_style.MODEL_COPY)
    assert robot.targets == ("smr", "smr_b", "smr_c")
    measured = pd.read_csv(quick / "measurements.csv")
    assert list(measured.target[:3]) == ["smr", "smr_b", "smr_c"]
    assert (measured.frame == "tracker").all()
    size = real_style.QUICK
    assert len(measured) == 3 * QUICK_POSES
    j2 = measured[measured.sweep == "j2"]
    assert j2.q2_deg.nunique() == size.sweep
    assert (j2.q3_deg == real_style.HOME_DEG[2]).all()  # the controller's J3 holds; the model's
    model_q = robot.from_controller(np.deg2rad(j2[list(robot.joint_columns)].to_numpy()))
    np.testing.assert_allclose(model_q[:, 2], model_q[:, 1], atol=1e-12)  # joint_3 moves with J2
    for name in ("identified.csv", "predictions.csv", "predictions_without_model_error.csv",
                 "holdout_kfold_scaled.csv",
                 "holdout_sweep_scaled.csv", "REPORT.md", "truth.json"):
        assert (quick / name).is_file()
    predicted = pd.read_csv(quick / "predictions.csv")
    assert {"std_x_mm", "std_y_mm", "std_z_mm", "radius_95_mm"} <= set(predicted.columns)


def test_quick_run_normalised_errors_are_one_scaled_and_several_stated(quick):
    summary = pd.read_csv(quick / "real_style.csv").set_index("check")
    low, high = QUICK_RANGE
    for check in ("4-fold, stratified by sweep", "leave-one-sweep-out"):
        row = summary.loc[check]
        assert low <= row.normalised_rms_scaled <= high, (check, row.normalised_rms_scaled)
        assert row.normalised_rms_stated >= 3.0, (check, row.normalised_rms_stated)


def test_quick_run_stated_errors_are_the_scaled_times_each_fold_s_scale(quick):
    """C_i with σ̂ is s² times C_i with σ (holdout.py): the table's stated RMS is that."""
    table = pd.read_csv(quick / "holdout_kfold_scaled.csv")
    for fold, part in table.groupby("fold"):
        assert part.noise_scale.nunique() == 1, fold
    summary = pd.read_csv(quick / "real_style.csv").set_index("check")
    stated = table[[f"normalised_{a}" for a in "xyz"]].to_numpy() * table.noise_scale.to_numpy()[
        :, None]
    assert summary.loc["4-fold, stratified by sweep"].normalised_rms_stated == pytest.approx(
        np.sqrt(np.mean(stated**2)), rel=1e-12)


def test_committed_report_and_summary_are_those_of_the_committed_tables():
    robot = load_robot(COMMITTED / real_style.MODEL_COPY)
    summary = real_style.summarise(COMMITTED, real_style.FULL, quick=False)
    committed = pd.read_csv(COMMITTED / "real_style.csv")
    pd.testing.assert_frame_equal(summary, committed, check_exact=False, rtol=1e-12)
    text = real_style.report(COMMITTED, robot, committed, real_style.FULL)
    assert text == (COMMITTED / "REPORT.md").read_text(encoding="utf-8")


def test_committed_run_meets_the_issue_s_must_hold():
    summary = pd.read_csv(COMMITTED / "real_style.csv").set_index("check")
    for check in ("5-fold, stratified by sweep", "leave-one-sweep-out"):
        row = summary.loc[check]
        assert 0.8 <= row.normalised_rms_scaled <= 1.25, (check, row.normalised_rms_scaled)
        assert row.normalised_rms_stated >= 3.0
        assert row.stated_by_command == pytest.approx(row.normalised_rms_stated, rel=1e-6)


def test_committed_predict_is_honest_on_the_kept_back_poses_with_the_recorded_model_error():
    """The kept-back poses' normalised RMS with the model error identified.csv records lies in
    its χ² interval, where σ̂ alone does not; predict's std is the estimate's (--model-error
    off) with τ² added; τ is the one the k-fold table's rows of random poses give again."""
    summary = pd.read_csv(COMMITTED / "real_style.csv").set_index("check")
    kept = summary.loc["predict on kept-back poses"]
    assert kept.interval_low <= kept.normalised_rms_scaled <= kept.interval_high
    assert kept.normalised_rms_sigma_hat > kept.interval_high
    errors = real_style.model_error_summary(COMMITTED)
    assert "stratified by 'sweep'" in errors["source"] and "sweep = general" in errors["source"]
    assert errors["recorded_mm"] == pytest.approx(errors["general_mm"], rel=1e-9)
    assert errors["every_mm"] < errors["recorded_mm"]  # the sweeps show less of the gears' error
    std = [f"std_{a}_mm" for a in "xyz"]
    on = pd.read_csv(COMMITTED / "predictions.csv")
    off = pd.read_csv(COMMITTED / "predictions_without_model_error.csv")
    np.testing.assert_allclose(on[std]**2, off[std]**2 + errors["recorded_mm"]**2, rtol=1e-12)
    assert set(on.covariance) == {"scaled"} and set(off.model_error_mm) == {0.0}


def test_quick_run_records_the_model_error_of_its_random_poses(quick):
    errors = real_style.model_error_summary(quick)
    assert "sweep = general" in errors["source"]
    assert errors["recorded_mm"] == pytest.approx(errors["general_mm"], rel=1e-9)
    assert errors["recorded_mm"] > 2 * real_style.SIGMA_MM  # gears and masses the model lacks
    assert (quick / "predictions_without_model_error.csv").is_file()
