"""How an experiment sets its plans against a reference plan of the same m, and their prediction
against the Monte-Carlo interval."""

from __future__ import annotations

import pandas as pd


def against_reference(frame: pd.DataFrame, reference: pd.Series,
                      names: tuple[tuple[str, str], ...]) -> pd.DataFrame:
    """A copy of ``frame`` (one row per plan, with ``m``, ``rho0_mm`` and the Monte-Carlo
    interval ``mc_ci_low_mm``, ``mc_ci_high_mm``) with ``mc_inside`` (the plan's ρ0 inside the
    interval) and, for each ``(column, name)`` of ``names``, ``name`` = the row's ``column`` /
    the reference row's of the same m - 1; ``reference`` marks one row per m."""
    frame = frame.copy()
    frame["mc_inside"] = (frame.mc_ci_low_mm <= frame.rho0_mm) & (frame.rho0_mm
                                                                  <= frame.mc_ci_high_mm)
    rows = frame[reference].set_index("m")
    for column, name in names:
        frame[name] = frame[column] / frame.m.map(rows[column]) - 1.0
    return frame
