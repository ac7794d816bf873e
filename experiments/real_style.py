"""A real-style campaign: the FANUC R-2000iC/165F fitted through the public commands, honestly.

A simulated dataset shaped as a laser-tracker session on a real arm (issue 20, item 10) is put
through ``python -m testbed measure``, ``identify`` and ``predict`` exactly as a user would, with
the files in the controller's angles (FANUC's J3 from the horizontal):

- the robot: the shipped FANUC model file with two more SMR sites on its tool (``smr_b``,
  ``smr_c``; a copy written beside the results), every pose measuring all three;
- the poses: axis-by-axis sweeps (each controller axis in turn across a range, the others at a
  home pose; ``sweep`` = ``j1`` … ``j6``), random poses (``general``), and random poses kept for
  the check of ``predict`` (never fitted);
- the truth: every length and offset off (``geometric12``), the tracker's registration and the
  SMRs' centres off, the arm's weight with the 5 kg tool and the J2 balancer, and two errors the
  model lacks: the links and tool 10 % heavier than the model's masses (``[truth] mass_scale``)
  and the gears' periodic transmission errors of a few arc-seconds
  (``[truth] transmission_error_arcsec``, :mod:`testbed.truth.transmission_error`), sized so
  that the fit's residuals are several times the tracker's noise (σ = 0.03 mm per coordinate);
- the fit: the minimal set of geometry, compliances (which the weight shows), registration and
  SMR centres, damped Gauss–Newton, ``--accept-residuals``; each held-out check (k-fold
  stratified by sweep, and leave-one-sweep-out) run twice, with the covariance scaled by σ̂ and
  with the stated σ, and the normalised held-out errors (error over the std predicted for that
  row: the measurement's own noise and the estimate's error, :mod:`testbed.estimator.holdout`)
  pooled over the folds;
- the check of ``predict`` on the kept-back poses, its std with the measurement's own noise
  against the measured error: with the model error at a new pose that the k-fold check measured
  and ``identified.csv`` records (τ, :mod:`testbed.estimator.model_error`) and the tracker's σ;
  without it (``--model-error off``: the estimate's error alone) and σ̂; or stated, with σ.

Writes into the results folder (``results/real-style`` by default): the model file copy
``r2000ic_165f_three_smr.xml``, the scenario ``real_style.toml``, ``plan.csv``, the truth
``truth.json``, ``measurements.csv`` (with ``sweep``), ``validation_poses.csv`` and
``validation_measurements.csv``, ``identified.csv`` (and its registration), the held-out tables
``holdout_<kfold|sweep>_<scaled|stated>.csv``, ``predictions.csv`` (with the model error),
``predictions_without_model_error.csv`` (``--model-error off``) and ``fitted_predictions.csv``
(the fitted poses, for the fit's residuals), the summary table
``real_style`` (CSV + Markdown) and ``REPORT.md``. Run with the others by ``python -m
experiments``, they go into the subfolder ``real-style/`` of the study's folder (``FOLDER``).
``--quick`` (seconds, for the tests): sweeps of the first three axes only, a smaller dataset, 4
folds, and the stated covariance's errors read from the scaled tables (:func:`summarise`)
instead of run again.
"""

from __future__ import annotations

import contextlib
import io
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from experiments.common import entry_point, write_table
from testbed.atomic import write_csv, write_text
from testbed.errors import InputError

RESULTS = Path(__file__).resolve().parent.parent / "results" / "real-style"
FOLDER = "real-style"  # its subfolder when python -m experiments runs it with the others
MODEL_COPY = "r2000ic_165f_three_smr.xml"
CONFIG = "real_style.toml"
_SMR = '<site name="smr" pos="0.1 0 0.25" size="0.0191" material="smr" group="2"/>'
# two more SMRs on the tool, a hand's width apart, as a real calibration tool carries them [m]
_MORE_SMRS = ('<site name="smr_b" pos="-0.08 0.06 0.22" size="0.0191" material="smr" group="2"/>'
              '<site name="smr_c" pos="0.02 -0.1 0.18" size="0.0191" material="smr" group="2"/>')
GENERAL = "general"  # the random poses' block: the rows like the kept-back poses
SIGMA_MM = 0.01  # the tracker's noise per coordinate, the scenario's (a modern tracker at 3-5 m)
MASS_SCALE = 1.1  # the truth's links and tool 10 % heavier than the model's masses
TRANSMISSION_ARCSEC = 8.0  # the gears' error spread (the module): residuals 5-10 sigma
HOME_DEG = (0.0, 0.0, 0.0, 0.0, -90.0, 0.0)  # controller angles: upper arm up, tool down
# each controller axis's sweep about HOME_DEG, [deg]: (first, last)
SWEEP_RANGE_DEG = ((-90.0, 90.0), (-40.0, 50.0), (-50.0, 60.0), (-150.0, 150.0), (-125.0, 20.0),
                   (-170.0, 170.0))
# random poses: each controller axis uniform in (low, high), [deg], a working region in front of
# the arm (the tracker's side) that keeps the wrist away from its singularity
GENERAL_RANGE_DEG = ((-100.0, 100.0), (-35.0, 45.0), (-45.0, 50.0), (-150.0, 150.0),
                     (-120.0, -20.0), (-170.0, 170.0))


@dataclass(frozen=True)
class Size:
    """The dataset's size: the axes swept (the first ones), poses per sweep, random poses fitted,
    random poses kept for predict, and the folds of the k-fold check."""

    axes: int
    sweep: int
    general: int
    validation: int
    folds: int

    @property
    def checks(self) -> tuple[tuple[str, str], ...]:
        """Each held-out check's file name and label."""
        return (("kfold", f"{self.folds}-fold, stratified by sweep"),
                ("sweep", "leave-one-sweep-out"))


FULL = Size(axes=6, sweep=8, general=40, validation=20, folds=5)
QUICK = Size(axes=3, sweep=3, general=10, validation=4, folds=4)  # folds prime to the 3 SMRs a pose

SCENARIO_TOML = f"""# The real-style campaign's scenario (experiments/real_style.py), for --config.
[robot]
model = "{MODEL_COPY}"

[scenario]
name = "combined"
parameters = "geometric12+elastostatic5+base_frame+smr"
max_force_N = 0.0
loads_required = false
test_force_N = [0.0, 0.0, 0.0]
sigma_mm = {SIGMA_MM}
minimal_set = true

[model]
gravity = true

[truth]
deviating = "geometric12"
gravity = true
registration_std_mm = 10.0
registration_std_deg = 0.5
smr_std_mm = 1.0
mass_scale = {MASS_SCALE}
transmission_error_arcsec = {TRANSMISSION_ARCSEC}

[tracker]
frame = "tracker"
"""


def write_robot(out: Path) -> Path:
    """The shipped FANUC model file with the two more SMR sites, written to ``out``."""
    from testbed.robot.robot_model import ASSETS_DIR

    xml = (ASSETS_DIR / "fanuc_r2000ic_165f" / "r2000ic_165f.xml").read_text(encoding="utf-8")
    if xml.count(_SMR) != 1:
        raise InputError("the shipped FANUC model file's smr site is not the one this experiment "
                         "adds its two SMRs beside; update experiments/real_style.py")
    path = out / MODEL_COPY
    write_text(path, xml.replace(_SMR, _SMR + _MORE_SMRS))
    return path


def poses(robot, size: Size, rng: np.random.Generator) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The fitted poses (controller angles, ``sweep`` column) and the kept-back ones, each pose
    once (the tables' joint columns, [deg])."""
    n = robot.n_joints
    sweeps = []
    for j, (low, high) in enumerate(SWEEP_RANGE_DEG[:size.axes]):
        q = np.tile(HOME_DEG, (size.sweep, 1))
        q[:, j] = np.linspace(low, high, size.sweep)
        sweeps.append((f"j{j + 1}", q))
    low, high = np.array(GENERAL_RANGE_DEG).T
    general = low + (high - low) * rng.random((size.general + size.validation, n))
    rows = [*sweeps, (GENERAL, general[:size.general])]
    fitted = pd.DataFrame(np.vstack([q for _, q in rows]), columns=robot.joint_columns)
    fitted.insert(0, "sweep", np.concatenate([[name] * len(q) for name, q in rows]))
    kept = pd.DataFrame(general[size.general:], columns=robot.joint_columns)
    return fitted, kept


def _every_target(table: pd.DataFrame, robot) -> pd.DataFrame:
    """Each pose's row once per target, pose by pose (``target`` column)."""
    k = len(robot.targets)
    out = table.loc[table.index.repeat(k)].reset_index(drop=True)
    out["target"] = list(robot.targets) * len(table)
    return out


def _command(main, argv: list[str]) -> str:
    """Run a public command's ``main`` in process; its printed report, or InputError with it."""
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer), contextlib.redirect_stderr(buffer):
        status = main([str(a) for a in argv[1:]])
    if status != 0:
        raise InputError(f"python -m testbed {argv[0]} failed:\n{buffer.getvalue()}")
    return buffer.getvalue()


_NORMALISED = [f"normalised_{axis}" for axis in "xyz"]
_INFLATED = [f"normalised_inflated_{axis}" for axis in "xyz"]
_RESIDUALS = [f"residual_{axis}_mm" for axis in "xyz"]
_POSITION = ["x_mm", "y_mm", "z_mm"]
_STD = ["std_x_mm", "std_y_mm", "std_z_mm"]


def run(options) -> list[str]:
    """The dataset, the commands on it, the tables and the report (the module)."""
    from testbed.cli import identify, measure, predict

    out = options.out
    out.mkdir(parents=True, exist_ok=True)
    size = QUICK if options.quick else FULL
    robot = _dataset(out, size, options.seed, measure)
    config = ["--config", out / CONFIG]
    base = ["identify", *config, "--measurements", out / "measurements.csv", "--accept-residuals"]
    for covariance in ("scaled",) if options.quick else ("scaled", "stated"):
        for check, how in (("kfold", ["--folds", size.folds, "--holdout-by", "sweep",
                                      "--model-error-from", GENERAL]),
                           ("sweep", ["--holdout-by", "sweep"])):
            name = f"holdout_{check}_{covariance}"
            keep = covariance == "scaled" and check == "kfold"  # the fit to all, written once
            identified = out / ("identified.csv" if keep else f"{name}_identified.csv")
            _command(identify.main, [
                *base, "--covariance", covariance, *how, "--holdout-out", out / f"{name}.csv",
                "--out", identified, "--registration-out",
                identified.with_name(identified.stem + "-registration.txt")])
            if not keep:  # the same fit to every measurement as identified.csv
                identified.unlink()
                identified.with_name(identified.stem + "-registration.txt").unlink()
    _portable(out / "identified.csv")
    for poses_file, predicted, error in (
            ("validation_poses.csv", "predictions.csv", "on"),
            ("validation_poses.csv", "predictions_without_model_error.csv", "off"),
            ("measurements.csv", "fitted_predictions.csv", "on")):
        _command(predict.main, ["predict", "--identified", out / "identified.csv", "--poses",
                                out / poses_file, "--model-error", error, "--out", out / predicted,
                                "--allow-extra-columns"])
    summary = summarise(out, size, options.quick)
    written = write_table(out, "real_style", summary,
                          "Normalised held-out errors of the real-style campaign")
    write_text(out / "REPORT.md", report(out, robot, summary, size))
    return written + ["REPORT.md"]


def _portable(identified: Path) -> None:
    """Name the robot in ``identified.csv`` by its path in the repository when the results lie in
    it (the reader takes such a path; identify writes a model file outside ``assets/`` by its
    absolute path), so that the committed file reads on any checkout; its SHA-256 still pins it."""
    root = RESULTS.parents[1]
    table = pd.read_csv(identified, dtype=str, keep_default_na=False)
    robot = (table["kind"] == "setting") & (table["name"] == "robot")
    path = Path(table.loc[robot, "value"].iloc[0])
    if path.is_absolute() and path.resolve().is_relative_to(root):
        table.loc[robot, "value"] = str(path.resolve().relative_to(root))
        write_csv(identified, table)


def _dataset(out: Path, size: Size, seed: int, measure) -> object:
    """The model file copy, the scenario, the plan and the measured session (the module)."""
    from testbed.robot.robot_model import load_robot

    robot = load_robot(write_robot(out))
    write_text(out / CONFIG, SCENARIO_TOML)
    fitted, kept = poses(robot, size, np.random.default_rng(seed))
    plan = _every_target(pd.concat([fitted.drop(columns="sweep"), kept], ignore_index=True), robot)
    write_csv(out / "plan.csv", plan)
    session_file = out / "session.csv"
    _command(measure.main, ["measure", "--config", out / CONFIG, "--plan", out / "plan.csv",
                            "--seed", seed, "--out", session_file, "--truth-out",
                            out / "truth.json"])
    session = pd.read_csv(session_file)
    session_file.unlink()
    n_fit = len(fitted) * len(robot.targets)
    measured = session.iloc[:n_fit].reset_index(drop=True)
    measured.insert(0, "sweep", _every_target(fitted, robot)["sweep"])
    write_csv(out / "measurements.csv", measured)
    validation = session.iloc[n_fit:].reset_index(drop=True)
    write_csv(out / "validation_measurements.csv", validation)
    write_csv(out / "validation_poses.csv", validation.drop(columns=[*_POSITION, "frame"]))
    return robot


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def summarise(out: Path, size: Size, quick: bool) -> pd.DataFrame:
    """One row per check: the held-out RMS, and the RMS of the normalised errors with the stated
    σ, with σ̂ and with σ̂ and the estimate's error inflated from the other folds (holdout.py).

    With the stated σ the covariance is the scaled one over s², fold by fold (C_i of holdout.py
    is s² times the stated one), so that a quick run reads it from the scaled table; the full run
    also runs ``--covariance stated`` and the table's ``stated_by_command`` column has its RMS.
    """
    from testbed.estimator.holdout import _normalised_rms_interval
    from testbed.estimator.identified_model_file import read_identified_model

    sigma_hat = read_identified_model(out / "identified.csv").covariance_scale * SIGMA_MM
    rows = []
    for check, how in size.checks:
        table = pd.read_csv(out / f"holdout_{check}_scaled.csv")
        normalised = table[_NORMALISED].to_numpy()
        stated = normalised * table["noise_scale"].to_numpy()[:, None]
        low, high = _normalised_rms_interval(normalised.size)
        row = {"check": how, "folds": table["fold"].nunique(), "held_out": len(table),
               "held_out_rms_mm": _rms(table[_RESIDUALS].to_numpy()),
               "normalised_rms_stated": _rms(stated),
               "normalised_rms_sigma_hat": _rms(normalised),
               "normalised_rms_scaled": _rms(table[_INFLATED].to_numpy()),
               "inflation_min": table["inflation"].min(), "inflation_max": table["inflation"].max(),
               "interval_low": low, "interval_high": high}
        if not quick:
            row["stated_by_command"] = _rms(pd.read_csv(out / f"holdout_{check}_stated.csv")
                                            [_NORMALISED].to_numpy())
        rows.append(row)
    rows.append(_kept_back(out, sigma_hat))
    return pd.DataFrame(rows)


def _kept_back(out: Path, sigma_hat: float) -> dict:
    """The summary's row of ``predict`` on the kept-back poses: each coordinate's error over the
    std a new measurement has, the prediction's (``std_*_mm``) and the tracker's noise together:
    scaled, with the model error predict includes and σ; σ̂ alone, the estimate's error
    (``--model-error off``) and σ̂; stated, that over σ̂/σ and σ."""
    from testbed.estimator.holdout import _normalised_rms_interval

    predicted = pd.read_csv(out / "predictions.csv")
    without = pd.read_csv(out / "predictions_without_model_error.csv")
    measured = pd.read_csv(out / "validation_measurements.csv")
    error = measured[_POSITION].to_numpy() - predicted[_POSITION].to_numpy()
    std, estimate = predicted[_STD].to_numpy(), without[_STD].to_numpy()
    scale = sigma_hat / SIGMA_MM
    low, high = _normalised_rms_interval(error.size)
    return {"check": "predict on kept-back poses", "folds": 1, "held_out": len(error),
            "held_out_rms_mm": _rms(error),
            "normalised_rms_stated": _rms(error / np.sqrt((estimate / scale)**2 + SIGMA_MM**2)),
            "normalised_rms_sigma_hat": _rms(error / np.sqrt(estimate**2 + sigma_hat**2)),
            "normalised_rms_scaled": _rms(error / np.sqrt(std**2 + SIGMA_MM**2)),
            "inflation_min": np.nan, "inflation_max": np.nan, "interval_low": low,
            "interval_high": high}


def fit_summary(out: Path, robot) -> dict:
    """The fit to every measurement: its residual RMS per coordinate against σ, σ̂/σ, and its
    compliances against the truth's."""
    import json

    from testbed.estimator.identified_model_file import read_identified_model

    model = read_identified_model(out / "identified.csv")
    fitted = pd.read_csv(out / "fitted_predictions.csv")
    measured = pd.read_csv(out / "measurements.csv")
    residual = measured[_POSITION].to_numpy() - fitted[_POSITION].to_numpy()
    truth = json.loads((out / "truth.json").read_text(encoding="utf-8"))
    true_k = truth["compliances_rad_per_Nm"]
    names = list(model.parameters.names)
    estimate = dict(zip(names, model.estimate, strict=True))
    std = dict(zip(names, model.std, strict=True))
    compliances = {name: (estimate[name], std[name], true_k[name]) for name in names
                   if name in true_k}
    own = {name: (estimate[name], std[name], truth["deviation"][name])  # standing for themselves
           for name, combination in zip(names, model.combinations, strict=True)
           if combination == name and name in truth["deviation"]}
    gear = np.array(truth["transmission_error"]["sine_rad"]), np.array(
        truth["transmission_error"]["cosine_rad"])
    gear_rms_arcsec = np.sqrt(np.sum(gear[0]**2 + gear[1]**2, axis=1) / 2) / (np.pi / 648000)
    return {"rows": len(measured), "poses": len(measured) // len(robot.targets),
            "parameters": len(names), "residual_rms_mm": _rms(residual),
            "ratio": _rms(residual) / SIGMA_MM, "scale": model.covariance_scale,
            "compliances": compliances, "own": own, "gear_rms_arcsec": gear_rms_arcsec,
            "mass_scale": truth.get("mass_scale", 1.0)}


def report(out: Path, robot, summary: pd.DataFrame, size: Size) -> str:
    """``REPORT.md``: what the dataset is, and what the commands made of it.

    Long because its body is the report's text, one template that reads as the report does.
    """
    from testbed.markdown_table import markdown_table

    fit = fit_summary(out, robot)
    checks = summary.set_index("check")
    kfold, sweep = (checks.loc[how] for _, how in size.checks)
    k_rows = "\n".join(
        f"| {name} | {true * 1e6:.4f} | {value * 1e6:.4f} ± {std * 1e6:.4f} | "
        f"{value / true:.3f} |" for name, (value, std, true) in fit["compliances"].items())
    own_rows = "\n".join(
        f"| {name} | {true:.4g} | {value:.4g} ± {std:.2g} | {(value - true) / std:+.1f} |"
        for name, (value, std, true) in fit["own"].items())
    gear = ", ".join(f"J{j + 1} {v:.1f}" for j, v in enumerate(fit["gear_rms_arcsec"]))
    by_kind = _kfold_by_kind(out, size)
    predicted = checks.loc["predict on kept-back poses"]
    errors = model_error_summary(out) | _pose_shared(out, size)
    predicted_estimate_mm = _rms(pd.read_csv(out / "predictions_without_model_error.csv")[_STD])
    shown = summary[["check", "held_out", "held_out_rms_mm", "normalised_rms_stated",
                     "normalised_rms_sigma_hat", "normalised_rms_scaled", "inflation_min",
                     "inflation_max", "interval_low", "interval_high"]]
    return f"""# A real-style campaign on the FANUC R-2000iC/165F

Generated by `python -m experiments.real_style` (experiments/real_style.py); every number below is
computed from the files beside it.

## The dataset

A simulated laser-tracker session shaped as a real one: the FANUC R-2000iC/165F with three SMRs
on its tool (`{MODEL_COPY}`, the shipped model file with `smr_b` and `smr_c` added), the files in
the controller's angles (J3 from the horizontal). {size.axes} axis-by-axis sweeps of
{size.sweep} poses each (`sweep` = `j1` … `j{size.axes}`, the other axes at the home pose
{list(HOME_DEG)}°), {size.general} random poses (`general`) and {size.validation} random poses
kept back for `predict` (`validation_*.csv`); every pose measures the three SMRs:
{fit["rows"]} fitted measurements of {fit["poses"]} poses. The scenario (`{CONFIG}`): every length
and offset off, the tracker's registration (10 mm, 0.5°) and the SMRs' centres (1 mm) off, the
arm's weight with the 5 kg tool and the J2 balancer in truth and model, the tracker's noise
σ = {SIGMA_MM} mm per coordinate. Two errors the model lacks: the links and tool weigh
{fit["mass_scale"]:g} times the model's masses, and every joint's gears have periodic
transmission errors (`[truth] transmission_error_arcsec = {TRANSMISSION_ARCSEC:g}`; RMS over a
revolution, arc-seconds: {gear}).

## The fit

`python -m testbed identify --config {CONFIG} --measurements measurements.csv --accept-residuals`
(damped Gauss–Newton), {fit["parameters"]} parameters of the minimal set. Residual RMS
{fit["residual_rms_mm"]:.4f} mm per coordinate, **{fit["ratio"]:.2f} times the tracker's noise**
(σ̂/σ = {fit["scale"]:.3f}, with the degrees of freedom; the covariance is scaled by it).

What the fit recovers of the truth. The parameters that the minimal set keeps as themselves (no
other parameter merged into them), against the truth's deviation (in each one's unit, mm or rad),
with the error in standard errors of the scaled covariance:

| parameter | truth | fitted ± std (scaled) | (fitted − truth) / std |
|---|---|---|---|
{own_rows}

The compliances the weight shows [µrad/(N·m)]. They are the model's only way to carry a weight
{100 * (fit["mass_scale"] - 1):.0f} % heavier than its masses, and the fit uses them for it: they
are not the truth's, by more than their standard errors, since the J2 balancer's torque does not
grow with the masses (the net torque on J2 grows by more than the masses do) and the gears' errors
pull on every parameter. The truth the model cannot describe (the heavier weight, the gears)
stays in the residuals and in these biases, which the held-out checks below measure.

| compliance | truth | fitted ± std (scaled) | fitted / truth |
|---|---|---|---|
{k_rows}

## Held-out errors

Each check identifies from the other measurements and normalises every held-out coordinate's error
by the std predicted for it (the measurement's own noise and the estimate's error at the pose,
testbed/estimator/holdout.py): **stated**, with the tracker's σ (`--covariance stated`);
**σ̂ alone**, the covariance scaled by the fit's residuals; **scaled**, with σ̂ and the estimate's
error J Σ Jᵀ inflated by λ² from the *other* folds' held-out residuals (the design effect of
errors that repeat along a sweep; `inflation` in the tables). The 95 % interval is where the RMS
lies if the error model holds. The k-fold check deals the poses to the folds in turn within each
sweep, a pose's three SMRs held out together: a fit that saw the pose through another SMR would
have taken up part of that pose's own error (the three SMRs of a pose share
{100 * errors["pose_share"]:.1f} % of the kept-back error's square), and its held-out residual
would understate the error at a new pose. Commands: `identify … --folds {size.folds} --holdout-by
sweep --model-error-from {GENERAL}` and `identify … --holdout-by sweep`, each with `--covariance
scaled` and `stated`. For `predict` (last row) **scaled** is its std with the model error τ below
and the tracker's σ, **σ̂ alone** its std without τ (`--model-error off`) and σ̂.

{markdown_table(shown)}

Under the k-fold check the normalised RMS is {kfold.normalised_rms_scaled:.3f} scaled (σ̂ alone
{kfold.normalised_rms_sigma_hat:.3f}) where the stated σ gives {kfold.normalised_rms_stated:.2f};
leaving out whole sweeps it is {sweep.normalised_rms_scaled:.3f} scaled, where σ̂ alone gives
{sweep.normalised_rms_sigma_hat:.3f} (the fits that miss a sweep extrapolate, and their errors
repeat along the sweep, which the fit's covariance treats as independent) and the stated σ
{sweep.normalised_rms_stated:.2f}: the unscaled uncertainties are several times too small.

## Predictions on new poses

The k-fold check also measures the model's error at a pose the fit did not see, beyond the
tracker's noise and the estimate's error (testbed/estimator/model_error.py): τ² = mean r² − σ² −
mean J Σ Jᵀ over the held-out coordinates, one number for the three. `identify` records it in
`identified.csv` (`model_error_mm` = {errors["recorded_mm"]:.5f} mm, `model_error_source`:
"{errors["source"]}"), and `predict` adds τ² I to J Σ Jᵀ in its std_x/y/z_mm and radius_95_mm
(columns `covariance` and `model_error_mm` say what it used): the error of the prediction about
where the SMR really is, at a pose like the held-out ones; a measurement adds the tracker's σ.
It is taken from the {errors["general_rows"]} held-out rows of random poses
(`--model-error-from {GENERAL}`; recomputed from `holdout_kfold_scaled.csv`:
{errors["general_mm"]:.5f} mm), the rows like the kept-back ones: the sweeps hold five axes still,
whose gear errors the fit then takes for offsets, and show less of it (normalised RMS scaled
{by_kind["sweep"]:.3f} on the sweeps' held-out rows, {by_kind["general"]:.3f} on the random
poses'), so that τ from every held-out row, {errors["every_mm"]:.5f} mm, is too small for random
poses. Why τ and not λ²: at poses like the fitted ones the estimate's error is a small part of the
prediction's (J Σ Jᵀ about {predicted_estimate_mm:.3f} mm per coordinate against the kept-back
poses' error of {predicted.held_out_rms_mm:.3f} mm); what is missing there is the model's own error at
the pose, which no factor on J Σ Jᵀ carries, while λ² is the correction for a fit extrapolating to
a sweep it never saw, where the estimate's error is what grows.

`predict` on the {size.validation} kept-back random poses (`predictions.csv`, and
`predictions_without_model_error.csv` with `--model-error off`), each coordinate's error over
√(std² + σ²): normalised RMS **{predicted.normalised_rms_scaled:.3f}** with τ
({predicted.interval_low:.3f} to {predicted.interval_high:.3f} holds it with 95 % for a correct
error model), {errors["kept_back_with_every"]:.3f} with τ from every held-out row,
{predicted.normalised_rms_sigma_hat:.3f} without τ but with σ̂ as the measurement's noise, and
{predicted.normalised_rms_stated:.2f} stated. The interval counts the {3 * predicted.held_out:.0f}
coordinates as independent; the three SMRs of a pose share its error, so the RMS spreads as that of
about {size.validation * 3} coordinates, {errors["pose_low"]:.3f} to {errors["pose_high"]:.3f}.
"""


def model_error_summary(out: Path) -> dict:
    """The model error at a new pose: τ as ``identified.csv`` records it and its source; τ
    recomputed from the k-fold table's rows of random poses, and from all its rows (the module
    testbed.estimator.model_error's τ², each row's noise σ² and estimate error J Σ Jᵀ read back
    from its predicted std, noise scale and fold); and the kept-back poses' normalised RMS with
    τ from all rows, which the random poses' own τ replaces."""
    from testbed.estimator.identified_model_file import read_identified_model

    recorded = read_identified_model(out / "identified.csv").model_error
    table = pd.read_csv(out / "holdout_kfold_scaled.csv")
    general = pd.read_csv(out / "measurements.csv")["sweep"].to_numpy()[table["row"] - 1] \
        == GENERAL
    r2 = table[_RESIDUALS].to_numpy()**2
    estimate = (table[[f"predicted_std_{a}_mm" for a in "xyz"]].to_numpy()**2
                - (table["noise_scale"].to_numpy()[:, None] * SIGMA_MM)**2)

    def tau(rows) -> float:
        return float(np.sqrt(max(np.mean(r2[rows]) - np.mean(estimate[rows]) - SIGMA_MM**2, 0)))

    every = tau(slice(None))
    predicted = pd.read_csv(out / "predictions_without_model_error.csv")
    error = (pd.read_csv(out / "validation_measurements.csv")[_POSITION].to_numpy()
             - predicted[_POSITION].to_numpy())
    with_every = _rms(error / np.sqrt(predicted[_STD].to_numpy()**2 + every**2 + SIGMA_MM**2))
    return {"recorded_mm": recorded.std_mm, "source": recorded.source,
            "general_mm": tau(general), "general_rows": int(general.sum()), "every_mm": every,
            "kept_back_with_every": with_every}


def _pose_shared(out: Path, size: Size) -> dict[str, float]:
    """The kept-back errors' share of their square that a pose's targets have in common (the
    square of their mean over the targets), and the 95 % range of the normalised RMS of one
    unit-variance coordinate per pose and axis (√(χ²/N), N = 3 per pose)."""
    from testbed.estimator.holdout import _normalised_rms_interval

    predicted = pd.read_csv(out / "predictions.csv")
    error = (pd.read_csv(out / "validation_measurements.csv")[_POSITION].to_numpy()
             - predicted[_POSITION].to_numpy()).reshape(size.validation, -1, 3)
    low, high = _normalised_rms_interval(3 * size.validation)
    return {"pose_share": float(np.mean(error.mean(axis=1)**2) / np.mean(error**2)),
            "pose_low": low, "pose_high": high}


def _kfold_by_kind(out: Path, size: Size) -> dict[str, float]:
    """The k-fold check's normalised RMS (σ̂, inflated) on the sweeps' rows and the random ones'."""
    table = pd.read_csv(out / "holdout_kfold_scaled.csv")
    blocks = pd.read_csv(out / "measurements.csv")["sweep"].to_numpy()[table["row"] - 1]
    general = blocks == "general"
    values = table[_INFLATED].to_numpy()
    return {"sweep": _rms(values[~general]), "general": _rms(values[general])}


_main = entry_point("real_style", __doc__, run)


def main(argv: list[str] | None = None) -> int:
    """``python -m experiments.real_style``: the shared options, the results into
    ``results/real-style`` unless ``--out`` (or ``--quick``, which needs one) says otherwise."""
    argv = sys.argv[1:] if argv is None else list(argv)
    if not any(arg in ("--out", "--quick", "-h", "--help") or arg.startswith("--out=")
               for arg in argv):
        argv += ["--out", str(RESULTS)]
    return _main(argv)

if __name__ == "__main__":
    raise SystemExit(main())
