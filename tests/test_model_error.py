"""The model error at a new pose: measured from held-out rows, recorded, and in predict's std.

References: residuals drawn with a known τ beside the tracker's noise and the estimate's error
(a Monte-Carlo whose τ the estimate must find within its sampling spread); the k-fold deal
against the poses it was given; predict's std without the model error, plus τ² by hand, and the
radius of that covariance from position_uncertainty (itself checked against the χ² quantile and
Gaussian draws in test_predict_uncertainty).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pandas as pd
import pytest
from cell_truth import cell_truth, loaded_poses, measurement_table, weightless_config
from kr270 import on_kr270

from testbed.cli import identify as identify_command
from testbed.cli import predict as predict_command
from testbed.errors import InputError
from testbed.estimator.holdout import Folds, HoldoutResiduals, model_error_of, pose_numbers
from testbed.estimator.identified_model import IdentifiedModel
from testbed.estimator.identified_model_file import read_identified_model, write_identified_model
from testbed.estimator.model_error import ModelError
from testbed.estimator.position_uncertainty import radial_bound_mm
from testbed.pose_set import PoseSet

SIGMA_MM = 0.01


def _held_out(rng, tau_mm: float, rows: int, scale: float = 5.0, seen: int = 0):
    """One fold's held-out residuals with the variance σ² + J Σ Jᵀ + τ² per coordinate, from a
    fit scaled by ``scale``; the first ``seen`` rows repeat a fitted pose and carry 10 mm."""
    noise = np.broadcast_to(np.eye(3) * SIGMA_MM**2, (rows, 3, 3))
    lever = rng.standard_normal((rows, 3, 2)) * 0.02
    estimate = lever @ np.swapaxes(lever, 1, 2)
    truth = noise + estimate + tau_mm**2 * np.eye(3)
    residuals = np.einsum("nij,nj->ni", np.linalg.cholesky(truth), rng.standard_normal((rows, 3)))
    residuals[:seen] = 10.0
    new = np.arange(rows) >= seen
    return HoldoutResiduals(np.arange(rows), PoseSet.unloaded(np.zeros((rows, 6))), residuals,
                            scale**2 * noise + estimate, int(seen), "fold", scale, estimate,
                            "scaled", new_pose=new)


@pytest.mark.parametrize("tau_mm", [0.0, 0.05])
def test_the_model_error_is_the_held_out_variance_beyond_noise_and_estimate(rng, tau_mm):
    """3000 coordinates of new poses: τ² within four of its sampling std of the truth's; rows of
    fitted poses (10 mm residuals) are left out; no τ where the residuals need none."""
    parts = tuple(_held_out(rng, tau_mm, 500, seen=20) for _ in range(2))
    found = model_error_of(parts, "test")
    assert "960 held-out measurements of new poses" in found.source
    variance = SIGMA_MM**2 + 0.02**2 * 2 + tau_mm**2  # per coordinate, on average
    spread = variance * math.sqrt(2 / 2880)  # of the mean of 2880 squared normals
    if tau_mm == 0.0:
        assert found.std_mm**2 <= 4 * spread
    else:
        assert abs(found.std_mm**2 - tau_mm**2) < 4 * spread
    assert model_error_of(parts, "test", within=np.arange(20)) is None  # only fitted poses there


def test_k_fold_deals_poses_and_keeps_a_pose_s_targets_together():
    q = np.repeat(np.arange(6.0), 3)[:, None] * np.ones((1, 6)) / 10  # 6 poses, 3 targets each
    poses = pose_numbers(PoseSet.unloaded(q))
    np.testing.assert_array_equal(poses, np.repeat(np.arange(6), 3))
    folds = Folds.k_fold(18, 3, poses=poses)
    assert [list(f.rows) for f in folds.folds] == [[0, 1, 2, 9, 10, 11], [3, 4, 5, 12, 13, 14],
                                                   [6, 7, 8, 15, 16, 17]]
    assert "poses (6, every row with its pose)" in folds.how
    blocks = np.array(["a"] * 9 + ["b"] * 9, dtype=object)
    stratified = Folds.k_fold(18, 2, seed=3, blocks=blocks, column="sweep", poses=poses)
    for fold in stratified.folds:
        assert len(set(poses[fold.rows])) * 3 == len(fold.rows)  # whole poses
        assert {int(np.sum(blocks[fold.rows] == b)) // 3 for b in "ab"} <= {1, 2}
    with pytest.raises(InputError, match="7 folds of 6"):
        Folds.k_fold(18, 7, poses=poses)


@pytest.fixture(scope="module")
def folded(robot, tmp_path_factory):
    """A noisy weightless cell identified with a 4-fold check (48 poses), and its files."""
    tmp = tmp_path_factory.mktemp("model_error")
    truth = cell_truth(robot)
    poses = loaded_poses(robot, 48, seed=8)
    rng = np.random.default_rng(2)
    table = measurement_table(poses, truth.tracker_mm(poses) + rng.normal(0, 0.05, (48, 3)),
                              robot)
    table["day"] = ["one"] * 24 + ["two"] * 24
    path, out = tmp / "m.csv", tmp / "identified.csv"
    table.to_csv(path, index=False)
    config = weightless_config(tmp)
    argv = ["--measurements", str(path), "--config", config, "--out", str(out),
            "--accept-residuals", "--folds", "4", "--holdout-by", "day"]
    assert identify_command.main([*argv, "--model-error-from", "two"]) == 0
    return tmp, path, out, argv


def test_identify_records_the_model_error_its_folds_measured_and_predict_adds_it(
        folded, capsys):
    tmp, path, out, _ = folded
    model = read_identified_model(out)
    assert model.model_error is not None and model.model_error.std_mm > 0.01  # noise 5 σ
    assert "the rows day = two; 24 held-out measurements" in model.model_error.source
    runs = {}
    for switch in ("on", "off"):
        runs[switch] = tmp / f"predicted_{switch}.csv"
        assert predict_command.main(["--identified", str(out), "--poses", str(path),
                                     "--allow-extra-columns", "--model-error", switch, "--out",
                                     str(runs[switch])]) == 0
    printed = capsys.readouterr().out
    assert f"{model.model_error.std_mm:.5g} mm per coordinate" in printed and "left off" in printed
    on, off = (pd.read_csv(runs[s]) for s in ("on", "off"))
    std = [f"std_{a}_mm" for a in "xyz"]
    np.testing.assert_allclose(on[std] ** 2, off[std] ** 2 + model.model_error.std_mm**2,
                               rtol=1e-12)
    assert set(on["model_error_mm"]) == {model.model_error.std_mm}
    assert set(off["model_error_mm"]) == {0.0} and set(on["covariance"]) == {"scaled"}
    experiments = PoseSet.read_csv(path, model.robot, allow_extra=True)
    _, covariances = model.predict_with_covariance(experiments, model_error=False)
    by_hand = covariances + model.model_error.std_mm**2 * np.eye(3)
    np.testing.assert_allclose(on["radius_95_mm"], radial_bound_mm(by_hand), rtol=1e-9)


@pytest.mark.parametrize(("extra", "message"), [
    (["--model-error-from", "two"], None),
    (["--model-error-from", "three"], "no row of .* has day = 'three'; name one of its blocks "
                                      r"\(one, two\)"),
])
def test_a_model_error_block_must_be_one_of_the_column_s(folded, capsys, extra, message):
    tmp, _, _, argv = folded
    if message is None:
        no_column = [a for a in argv if a not in ("--holdout-by", "day")]
        assert identify_command.main([*no_column, *extra]) != 0
        assert "--model-error-from two names a block of --holdout-by" in capsys.readouterr().err
        return
    assert identify_command.main([*argv, *extra]) != 0
    assert re.search(message, capsys.readouterr().err)


def _with_error(robot) -> IdentifiedModel:
    scenario = on_kr270("geometric")
    params = scenario.parameters
    return IdentifiedModel(robot, "geometric", params, np.zeros(len(params)),
                           np.full(len(params), 1e-3), params.names,
                           model_error=ModelError(0.04, "4-fold, poses dealt in turn; 48 rows"))


@pytest.mark.parametrize(("old", "new", "message"), [
    ("setting,model_error_mm,0.04,,mm,", "setting,model_error_mm,-0.04,,mm,",
     "model_error_mm is -0.04, a std in mm is >= 0"),
    ("setting,model_error_mm,0.04,,mm,", "setting,model_error_mm,0.04,,m,",
     "the unit of model_error_mm is 'mm', not 'm'"),
    ("setting,model_error_mm,0.04,,mm,", "setting,model_error_mm,inf,,mm,",
     "model_error_mm: 'inf' is not a finite number"),
    ("setting,model_error_mm,0.04,,mm,\n", "", "model_error_source without model_error_mm"),
    ('setting,model_error_source,"4-fold, poses dealt in turn; 48 rows",,,',
     "setting,model_error_source,,,,", "model_error_source is empty"),
])
def test_the_model_error_reads_back_and_a_malformed_one_is_refused(robot, tmp_path, old, new,
                                                                   message):
    path = tmp_path / "identified.csv"
    model = _with_error(robot)
    write_identified_model(path, model)
    back = read_identified_model(path)
    assert back.model_error == model.model_error
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new))
    with pytest.raises(InputError, match=message):
        read_identified_model(path)


def test_rows_kept_back_measure_the_model_error_of_the_fit_written(robot, tmp_path, capsys):
    """--holdout N: τ from the N kept-back rows, the fit written being the one to the rest; the
    report prints it with its source; τ² is the kept-back rows' mean squared residual less the
    stated σ² and their J Σ Jᵀ, recomputed from the --holdout-out table (predicted std² − s²σ²,
    s the covariance scale of the fit written)."""
    truth = cell_truth(robot)
    poses = loaded_poses(robot, 48, seed=9)
    noise = np.random.default_rng(4).normal(0, 0.05, (48, 3))
    path, out = tmp_path / "m.csv", tmp_path / "identified.csv"
    measurement_table(poses, truth.tracker_mm(poses) + noise, robot).to_csv(path, index=False)
    assert identify_command.main(["--measurements", str(path), "--config",
                                  weightless_config(tmp_path), "--out", str(out),
                                  "--sigma-mm", "0.03", "--accept-residuals", "--holdout", "12",
                                  "--holdout-out",
                                  str(tmp_path / "held_out.csv")]) == 0
    printed = capsys.readouterr().out
    error = read_identified_model(out).model_error
    assert error.source == "--holdout 12, spread evenly; 12 held-out measurements of new poses"
    assert f"{error.std_mm:.5f} mm per coordinate, from --holdout 12" in printed
    table = pd.read_csv(tmp_path / "held_out.csv")
    sigma = 0.03  # --sigma-mm: isotropic, where the cell's tracker grows with the range
    r2 = table[[f"residual_{a}_mm" for a in "xyz"]].to_numpy()**2
    estimate = table[[f"predicted_std_{a}_mm" for a in "xyz"]].to_numpy()**2 - (
        read_identified_model(out).covariance_scale * sigma)**2  # s of the fit written
    by_hand = np.mean(r2) - sigma**2 - np.mean(estimate)
    assert by_hand > 0 and error.std_mm == pytest.approx(math.sqrt(by_hand), rel=1e-9)


def test_rows_kept_back_whose_poses_were_fitted_record_no_model_error(robot, tmp_path, capsys):
    """Each pose measured twice and every other row kept back: the fit saw every kept-back pose,
    so no model error is recorded, and the report says why, with the fix."""
    truth = cell_truth(robot)
    poses = loaded_poses(robot, 24, seed=3)
    table = measurement_table(poses, truth.tracker_mm(poses), robot)
    path, out = tmp_path / "twice.csv", tmp_path / "identified.csv"
    table.loc[table.index.repeat(2)].to_csv(path, index=False)
    assert identify_command.main(["--measurements", str(path), "--config",
                                  weightless_config(tmp_path), "--out", str(out), "--holdout",
                                  "24"]) == 0
    assert "no model error at a new pose recorded" in capsys.readouterr().out
    assert read_identified_model(out).model_error is None
