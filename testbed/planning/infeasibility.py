"""Why a scenario's constraints admit (almost) no pose: each constraint's toll over sampled poses.

When the sampler finds too few feasible configurations, the user needs to know which constraint
rules the poses out, by how much, and what to change. :func:`why_infeasible` takes the poses the
sampler drew (aimed and rounded as it draws them) and counts, per constraint, the poses that break
it and the best margin any of them reaches (how far the constraint is from admitting one pose):
C1-C4 and the closed-form screen of C7 on every pose
(:meth:`~testbed.planning.feasibility.Feasibility.constraint_values`, read in its column order),
then C5-C7 in MuJoCo, or the robot's own collision model without a cell, on those that pass. The
constraint that rules out the most poses is named with its fix.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from testbed.planning.feasibility import Feasibility

_MUJOCO_POSES = 512  # C5-C7 checked on at most this many of the poses that pass C1-C4


@dataclass(frozen=True)
class _ConstraintToll:
    """One constraint over the sampled poses.

    Attributes:
        label: The constraint as messages name it (``"C4 SMR height"``).
        failing: How many poses break it.
        checked: How many poses it was checked on.
        best_margin: The largest margin any checked pose has (>= 0: some pose keeps it), in
            ``unit``.
        unit: The margin's unit.
        fix: What to change so that it admits poses.
        culprit: What it meets most often (``"box 'safety fence' in 454"``), "" if not known.
    """

    label: str
    failing: int
    checked: int
    best_margin: float
    unit: str
    fix: str
    culprit: str = ""

    def describe(self) -> str:
        culprit = f", most often {self.culprit}" if self.culprit else ""
        digits = 3 if self.unit.startswith("(") else 1  # a sine, or [mm], [deg], [N]
        return (f"{self.label} fails on {self.failing} of {self.checked}{culprit} (best margin "
                f"{self.best_margin:+.{digits}f} {self.unit})")


def why_infeasible(feasibility: Feasibility, q_rad: np.ndarray,
                   force_N: np.ndarray | None = None) -> str:
    """What rules out the poses ``q_rad`` (N, n) [rad], one sentence per constraint and the fix.

    Args:
        feasibility: The scenario's constraints on its robot.
        q_rad: The sampled configurations, as the sampler checks them.
        force_N: The probe load the sampler checks them with, shape (3,), or None.
    """
    q = np.asarray(q_rad, dtype=float).reshape(-1, feasibility.robot.n_joints)
    tolls, passing = _closed_form(feasibility, q, force_N)
    tolls += _simulated(feasibility, q[passing][:_MUJOCO_POSES])
    breaking = [t for t in tolls if t.failing]
    if not breaking:
        return f"every constraint holds on some of the {len(q)} poses drawn"
    worst = max(breaking, key=lambda t: (t.failing / t.checked, -t.best_margin))
    return (f"of {len(q)} poses drawn, {int(passing.sum())} keep C1-C4 and the SMR's facing "
            f"(C7 in closed form); " + "; ".join(t.describe() for t in breaking)
            + f". {worst.label} rules out the most: {worst.fix}")


def _closed_form(feasibility: Feasibility, q: np.ndarray, force_N) -> tuple[list, np.ndarray]:
    """The tolls of C1-C4 and C7's screen, and which poses keep them all."""
    force = None if force_N is None else np.broadcast_to(force_N, q.shape[:-1] + (3,))
    values = feasibility.constraint_values(q, force)
    tolls, start = [], 0
    for label, width, to_margin, unit, fix in _columns(feasibility):
        g = values[:, start:start + width].max(axis=-1)
        start += width
        tolls.append(_ConstraintToll(label, int((g > 0).sum()), len(q), float(np.max(to_margin(g))),
                                    unit, fix))
    if start != values.shape[1]:
        raise AssertionError(f"the diagnosis reads {start} constraint columns of "
                             f"{values.shape[1]}: Feasibility.constraint_values changed its order")
    return tolls, np.all(values <= 0, axis=-1)


def _columns(feasibility: Feasibility) -> list[tuple]:
    """Each constraint group of ``constraint_values``, in its order: (label, columns, g -> margin,
    unit, fix)."""
    robot, c = feasibility.robot, feasibility.constraints
    out = [("C1 joint limits", 2 * robot.n_joints, _negated_deg, "deg",
            "check the joint ranges of the model file")]
    if robot.controller is not None:
        width = robot.controller.limit_values(np.zeros((1, robot.n_joints))).shape[-1]
        out.append(("C1 controller range", width, _negated_deg, "deg",
                    "check testbed:controller_range_deg in the model file"))
    out += [("C4 SMR height", 1, np.negative, "mm", f"lower [constraints] min_smr_height_mm "
             f"({c.min_smr_height_mm:.4g} mm)"),
            ("C4 SMR radius", 1, np.negative, "mm", f"lower [constraints] min_smr_radius_mm "
             f"({c.min_smr_radius_mm:.4g} mm)")]
    if c.workspace_box_mm is not None:
        out.append(("C4 workspace box", 6, np.negative, "mm", "widen [constraints] "
                    "workspace_box_mm"))
    out += [("C2 load", 1, np.negative, "N", f"lower the loads to [constraints] max_force_N "
             f"({c.max_force_N:g} N)"),
            ("C3 tool tilt", 1, functools.partial(_cone_margin_deg, half_deg=c.max_tool_tilt_deg),
             "deg", f"raise [constraints] max_tool_tilt_deg ({c.max_tool_tilt_deg:g}°), or let "
             f"poses go unloaded ([scenario] loads_required = false)")]
    if feasibility.cell is None:
        return out
    tracker = feasibility.tracker
    out.append(("C7 acceptance", 1, functools.partial(
        _cone_margin_deg, half_deg=tracker.acceptance_half_angle_deg), "deg", _tracker_fix(tracker)))
    if tracker.elevation_range_deg:
        out.append(("C7 tracker elevation", 2, np.negative, "(sine of the elevation)",
                    "widen [tracker] elevation_range_deg, or place the tracker where the SMR "
                    "stays inside it ([tracker] position_mm)"))
    return out


def _negated_deg(g: np.ndarray) -> np.ndarray:
    """The margin of a limit g [rad] <= 0, in [deg]."""
    return -np.rad2deg(g)


def _cone_margin_deg(g: np.ndarray, half_deg: float) -> np.ndarray:
    """The margin in [deg] of a cone constraint g = cos(half-angle) − cos(angle) <= 0."""
    half = np.deg2rad(half_deg)
    return np.rad2deg(half - np.arccos(np.clip(np.cos(half) - g, -1.0, 1.0)))


def _tracker_fix(tracker) -> str:
    head = ", ".join(f"{v:.0f}" for v in tracker.position_mm)
    return (f"place the tracker where the SMR can face it (the head is at ({head}) mm: "
            f"[tracker] position_mm, or the robot's <model>.cell.toml, docs/cell.md), turn the "
            f"SMR's opening ([tracker] smr_axis), or widen [tracker] acceptance_half_angle_deg "
            f"({tracker.acceptance_half_angle_deg:g}°)")


def _simulated(feasibility: Feasibility, q: np.ndarray) -> list[_ConstraintToll]:
    """The tolls MuJoCo finds on poses that keep C1-C4: C5-C7 in a cell, else the robot's own
    collision model."""
    if not len(q):
        return []
    if feasibility.cell is None:
        from testbed.cell.robot_collisions import RobotCollisions

        check = RobotCollisions.cached(feasibility.robot).check(q)
        return [_ConstraintToll("the robot's own collisions", int((~check.collision_free).sum()),
                               len(q), float(check.margin_mm.max()), "mm",
                               "the arm meets itself or the floor in these poses: check the "
                               "model file's collision geoms and <contact><exclude> pairs",
                               _most_common(check.pair, check.margin_mm, check.labels))]
    from testbed.cell import CellChecker, CellModel

    model = CellModel.cached(feasibility.robot, feasibility.cell, feasibility.tracker)
    with CellChecker(model) as checker:
        check = checker.check(q)
    cell = feasibility.cell
    return [
        _ConstraintToll("C5 collision", int((~check.collision_free).sum()), len(q),
                       float(check.collision_margin_mm.max()), "mm",
                       f"move or shrink the obstacles ([cell], or the robot's <model>.cell.toml), "
                       f"or lower [cell] clearance_mm ({cell.clearance_mm:g} mm)",
                       _most_common(check.collision_pair, check.collision_margin_mm, check.labels)),
        _ConstraintToll("C6 line of sight", int((~check.in_sight).sum()), len(q),
                       float(check.sight_margin_mm.max()), "mm",
                       "place the tracker where nothing stands in the beam ([tracker] "
                       "position_mm, or the robot's <model>.cell.toml), or lower [cell] "
                       f"beam_clearance_mm ({cell.beam_clearance_mm:g} mm)",
                       _most_common(check.sight_blocker[:, None], check.sight_margin_mm,
                                    check.labels)),
        _ConstraintToll("C7 acceptance (MuJoCo)", int((~check.accepted).sum()), len(q),
                       float(np.minimum(check.acceptance_margin_deg,
                                        check.elevation_margin_deg).max()), "deg",
                       _tracker_fix(feasibility.tracker)),
    ]


def _most_common(geoms: np.ndarray, margin: np.ndarray, labels) -> str:
    """``"A and B (in 12)"``: the geoms named most often where the margin is negative."""
    failing = geoms[(margin < 0) & np.all(geoms >= 0, axis=-1)]
    if not len(failing):
        return ""
    names, counts = np.unique([" and ".join(labels[g] for g in row) for row in failing],
                              return_counts=True)
    k = int(np.argmax(counts))
    return f"{names[k]} (in {counts[k]})"
