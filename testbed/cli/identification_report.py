"""What ``python -m testbed identify`` prints: the fit, the merges, the registration, the holdout."""

from __future__ import annotations

import numpy as np


def fit_lines(result, scenario_name: str) -> list[str]:
    """The identification's summary: parameters, measurements, iterations, residuals, noise."""
    return [f"identified {len(result.parameters)} parameters of '{scenario_name}' from "
            f"{len(result.residuals_mm)} measurements ({result.method}, {result.iterations} "
            f"iteration(s), {result.time_s:.3f} s)",
            f"  residual RMS {result.rms_mm:.5f} mm, sigma-hat {result.sigma_hat_mm:.5f} mm, "
            f"chi2/dof {result.chi2_per_dof:.3g}, conditioning {result.conditioning:.3g}",
            f"  tracker: {result.noise}"]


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
    if holdout.repeated:
        lines.append(f"  note: {holdout.repeated} of them repeat a pose the fit saw; their "
                     f"residuals show the tracker's noise, not the model's error at new poses")
    return lines
