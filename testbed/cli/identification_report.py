"""What ``python -m testbed identify`` prints: the fit, the merges, the registration, the holdout."""

from __future__ import annotations

import numpy as np

from testbed.estimator.holdout import INTERVAL_LEVEL

_INTERVAL_PERCENT = f"{100 * INTERVAL_LEVEL:g}"
_MAX_FOLD_LINES = 20  # folds printed one a line; --holdout-out has them all

_STOPS = {"step": "step tolerance", "gradient": "gradient tolerance",
         "cost": "round-off floor of the cost", "iterations": "iteration limit",
         "damping": "damping limit", "linear": "one linear step"}


def fit_lines(result, scenario_name: str) -> list[str]:
    """The identification's summary: parameters, measurements, convergence, residuals, noise and
    the covariance the standard errors come from."""
    return [f"identified {len(result.parameters)} parameters of '{scenario_name}' from "
            f"{len(result.residuals_mm)} measurements ({result.method}, {result.iterations} "
            f"iteration(s), {result.time_s:.3f} s)",
            f"  solver: {_solver_line(result)}",
            f"  residual RMS {result.rms_mm:.5f} mm, sigma-hat {result.sigma_hat_mm:.5f} mm, "
            f"chi2/dof {result.chi2_per_dof:.3g}, conditioning {result.conditioning:.3g}",
            f"  tracker: {result.noise}",
            f"  standard errors: {covariance_label(result.covariance_basis, result.covariance_scale)}"]


def _solver_line(result) -> str:
    """How the iteration ended: the reason, iterations, final damping and cost."""
    if result.stop_reason == "linear":
        return f"Wu et al. eq. 10, one linear step; final cost {result.cost:.6g}"
    what = ("weighted residuals" if np.isnan(result.sigma_mm) else "residuals, mm^2")
    return (f"Levenberg-Marquardt, stopped on the {_STOPS.get(result.stop_reason, result.stop_reason)}"
            f" after {result.iterations} iteration(s), final damping {result.damping:.3g}, final "
            f"cost {result.cost:.6g} (sum of squared {what})")


def covariance_label(basis: str, scale: float) -> str:
    """Which covariance the standard errors use: ``stated sigma`` or ``scaled by sigma-hat``."""
    if basis == "scaled":
        return f"scaled by sigma-hat: covariance x {scale**2:.4g}, std x {scale:.4g} (sigma-hat/sigma)"
    return "stated sigma (the tracker's noise model, not scaled by the residuals)"


def outlier_lines(result) -> list[str]:
    """The measurements whose normalised residual exceeds the threshold, and those dropped."""
    lines = []
    if result.dropped:
        lines.append(f"  dropped {len(result.dropped)} outlier(s) and refitted without them: "
                     + ", ".join(f"row {o.row} ({o.target}, {o.normalised:.3g})"
                                 for o in result.dropped))
    if result.normalised is None:
        return lines
    found = result.outliers
    if not found:
        worst = int(np.nanargmax(result.normalised)) if np.any(np.isfinite(result.normalised)) else 0
        lines.append(f"  outliers: none above normalised residual {result.outlier_threshold:g} "
                     f"(largest {result.normalised[worst]:.3g}, row {result.rows[worst]})")
        return lines
    lines.append(f"  outliers (normalised residual above {result.outlier_threshold:g}; removed "
                 f"only with --drop-outliers K): row, target, normalised residual")
    lines += [f"    row {o.row:5d}  {o.target:<12s} {o.normalised:9.3f}" for o in found[:20]]
    if len(found) > 20:
        lines.append(f"    … and {len(found) - 20} more")
    return lines


def merge_lines(model) -> list[str]:
    """What merged into what, and what the kept parameters then stand for."""
    if not model.merged and not model.unseen:
        return []
    lines = []
    if model.merged:
        lines.append("  merged (the measurements see only the combinations below): "
                     + ", ".join(f"{name} into {into}" for name, into in model.merged))
        lines.append("  so " + ", ".join(f"{name}' = {combination}" for name, combination
                                          in zip(model.parameters.names, model.combinations,
                                                 strict=True) if combination != name))
    if model.unseen:
        lines.append(f"  not seen at all (held at nominal): {', '.join(model.unseen)}")
    return lines


def registration_lines(model) -> list[str]:
    """The base frame in the tracker frame found, as six numbers and as the 4 x 4 transform."""
    registration = model.registration
    if registration is None:
        return []
    x, y, z = registration.position_mm
    rx, ry, rz = registration.rotation_deg
    lines = ["registration found: the robot base frame in the tracker frame (p_T = T p_B)",
             f"  x {x:.4f} mm, y {y:.4f} mm, z {z:.4f} mm, rx {rx:.5f} deg, ry {ry:.5f} deg, "
             f"rz {rz:.5f} deg (R = Rx Ry Rz)"]
    for i, row in enumerate(registration.transform):
        lines.append(("  T = " if i == 0 else "      ")
                     + "[" + " ".join(f"{v:12.8f}" for v in row[:3]) + f" {row[3]:14.4f}]")
    if registration.held:
        into = dict(model.merged)
        held = [f"{name} (merged into {into[name]})" if name in into else f"{name} (not identified)"
                for name in registration.held]
        lines.append(f"  held at nominal: {', '.join(held)}: the transform holds their nominal "
                     f"values; the parameters they merged into carry them")
    return lines


def holdout_lines(holdout, result, seed: int | None) -> list[str]:
    """The kept-back measurements' residuals against the fitted ones'."""
    if holdout is None:
        return []
    m = len(holdout.rows) + len(result.residuals_mm)
    rows = ", ".join(str(row + 1) for row in holdout.rows[:12]) + (", …" if len(holdout.rows) > 12
                                                                   else "")
    how = "spread evenly" if seed is None else f"drawn with seed {seed}"
    fitted = float(np.sqrt(np.mean(np.sum(result.residuals_mm**2, axis=1))))
    rms, most = holdout.rms_axis_mm, holdout.max_axis_mm
    lines = [f"held out {len(holdout.rows)} of {m} measurements ({how}; rows {rows})",
             f"  residual RMS {holdout.rms_mm:.5f} mm, max {holdout.max_mm:.5f} mm (distance); "
             f"fitted measurements: RMS {fitted:.5f} mm",
             f"  per axis: RMS x {rms[0]:.5f}, y {rms[1]:.5f}, z {rms[2]:.5f} mm; max |x| "
             f"{most[0]:.5f}, |y| {most[1]:.5f}, |z| {most[2]:.5f} mm"]
    lines += _prediction_lines(holdout)
    if holdout.repeated:
        lines.append(f"  note: {holdout.repeated} of them repeat a pose the fit saw; their "
                     f"residuals show the tracker's noise, not the model's error at new poses")
    return lines


def _prediction_lines(holdout, scales: tuple[float, float] | None = None) -> list[str]:
    """What the fit predicts for held-out measurements, and how their errors compare with it;
    ``scales``: the smallest and largest sigma-hat/sigma of the fits (default the holdout's)."""
    low, high = holdout.interval
    z = holdout.normalised_rms
    least, most = scales or (holdout.noise_scale, holdout.noise_scale)
    basis = ("the stated sigma" if least == most == 1.0
             else f"noise and covariance scaled by sigma-hat/sigma = {least:.4g}" if least == most
             else f"noise and covariance scaled by each fit's sigma-hat/sigma, {least:.4g} to "
                  f"{most:.4g}")
    lines = [f"  predicted by the fit: RMS {holdout.predicted_rms_mm:.5f} mm (the tracker's noise "
             f"plus the estimate's error at these poses, J Sigma J^T; {basis})",
             f"  normalised errors (error / predicted std, per coordinate): RMS {z:.3f} over "
             f"{holdout.residuals_mm.size} coordinates; {_INTERVAL_PERCENT} % of such RMS lie in "
             f"[{low:.3f}, {high:.3f}] when the error model holds"]
    if z > high:
        lines.append(f"  the held-out errors are {z:.3g} times what the fit predicts: errors the "
                     f"model or the stated noise lacks; its standard errors are too small by as "
                     f"much")
    elif z < low:
        lines.append(f"  the held-out errors are {z:.3g} times what the fit predicts: smaller "
                     f"than the stated noise")
    return lines


def cross_validation_lines(checked) -> list[str]:
    """Each fold's held-out residuals against the prediction, the folds not fitted, the pool."""
    if checked is None:
        return []
    lines = [f"held out in turn: {checked.how}; each fold predicted by the fit to the other "
             f"measurements"]
    fitted = {part.label: part for part in checked.fitted}
    unfitted = {entry.fold.label: entry for entry in checked.unfitted}
    shown = 0
    for label in checked.labels:
        if label in unfitted:  # always shown
            entry = unfitted[label]
            unseen = f"; they do not see {'; '.join(entry.unseen)}" if entry.unseen else ""
            lines.append(f"  {label}: {_measurements(len(entry.fold.rows))}, NOT FITTED: "
                         f"{entry.reason}{unseen}")
        elif shown < _MAX_FOLD_LINES:
            part, shown = fitted[label], shown + 1
            lines.append(f"  {label}: {_measurements(len(part.rows))}, RMS {part.rms_mm:.5f} mm, "
                         f"predicted {part.predicted_rms_mm:.5f} mm, normalised RMS "
                         f"{part.normalised_rms:.3f}")
    if len(fitted) > shown:
        lines.append(f"  … {len(fitted) - shown} more fitted folds (--holdout-out has every "
                     f"measurement)")
    folds = len(checked.fitted) + len(checked.unfitted)
    pooled = checked.pooled
    if pooled is None:
        return lines + ["  no fold could be fitted: nothing was checked; measure poses that "
                        "identify the parameters without any one fold"]
    rms, most = pooled.rms_axis_mm, pooled.max_axis_mm
    lines += [f"all held-out measurements of the {len(checked.fitted)} of {folds} folds fitted "
              f"({len(pooled.rows)} of {checked.m} measurements): RMS {pooled.rms_mm:.5f} mm, "
              f"max {pooled.max_mm:.5f} mm (distance)",
              f"  per axis: RMS x {rms[0]:.5f}, y {rms[1]:.5f}, z {rms[2]:.5f} mm; max |x| "
              f"{most[0]:.5f}, |y| {most[1]:.5f}, |z| {most[2]:.5f} mm"]
    scales = [part.noise_scale for part in checked.fitted]
    lines += _prediction_lines(pooled, (min(scales), max(scales)))
    inflated, factors = checked.inflated, checked.inflations
    if inflated is not None:
        low, high = inflated.interval
        lines += [f"  with the estimate's error inflated for residuals that repeat across rows "
                  f"(J Sigma J^T times lambda^2 from the other folds' held-out residuals, "
                  f"{min(factors):.3g} to {max(factors):.3g}): predicted RMS "
                  f"{inflated.predicted_rms_mm:.5f} mm, normalised RMS "
                  f"{inflated.normalised_rms:.3f} ({_INTERVAL_PERCENT} % interval [{low:.3f}, "
                  f"{high:.3f}])"]
    if checked.unfitted:
        lines.append(f"  not in these numbers: {', '.join(u.fold.label for u in checked.unfitted)}"
                     f" (not fitted, above): the model is not checked on those measurements")
    if checked.warned:
        lines.append(f"  note: the fits of {len(checked.warned)} of the folds warned that their "
                     f"residuals exceed the noise model, as the fit to all measurements may")
    if pooled.repeated:
        lines.append(f"  note: {pooled.repeated} held-out measurements repeat a pose their fold's "
                     f"fit saw; their residuals show the tracker's noise, not the model's error")
    return lines


def _measurements(n: int) -> str:
    return f"{n} measurement{'' if n == 1 else 's'}"
