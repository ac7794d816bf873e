"""The verdicts and margins of the cell's constraints C5-C7 at a batch of poses, and their messages.

A constraint holds where its margin is >= 0; margins are in [mm] for C5 and C6 and in [deg] for C7,
exact up to :data:`~testbed.cell.cell_model.REPORT_RANGE_MM` (C5, C6) and reported as that beyond.
Poses are numbered from 1 in messages, as the rows of a plan.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)  # holds arrays
class CellCheck:
    """C5-C7 at N poses.

    Attributes:
        collision_margin_mm: C5: the least signed distance between the robot and the cell, or
            between links that are not adjacent, minus ``clearance_mm``, shape (N,), in [mm].
        collision_pair: The two geoms of that distance, shape (N, 2); -1 where none is in range.
        sight_margin_mm: C6: the least distance of the beam (from the tracker head to
            ``beam_standoff_mm`` short of the SMR) from any geometry, minus
            ``beam_clearance_mm``, shape (N,), in [mm].
        sight_blocker: The geom of that distance, shape (N,); -1 where none is in range.
        incidence_deg: The angle between the beam (from the SMR to the head) and the SMR's
            opening axis, shape (N,), in [deg].
        acceptance_margin_deg: C7: the acceptance half-angle minus ``incidence_deg``, in [deg].
        elevation_deg: The beam's elevation above the tracker's x-y plane, shape (N,), in [deg].
        elevation_margin_deg: C7: how far ``elevation_deg`` lies inside the tracker's elevation
            range, shape (N,), in [deg]; inf where the tracker has none.
        labels: What messages call each geom, by geom id.
        clearance_mm: C5's clearance, in [mm].
        beam_clearance_mm: C6's clearance, in [mm].
        half_angle_deg: C7's acceptance half-angle, in [deg].
        elevation_range_deg: The tracker's elevation range, in [deg], or None.
    """

    collision_margin_mm: np.ndarray
    collision_pair: np.ndarray
    sight_margin_mm: np.ndarray
    sight_blocker: np.ndarray
    incidence_deg: np.ndarray
    acceptance_margin_deg: np.ndarray
    elevation_deg: np.ndarray
    elevation_margin_deg: np.ndarray
    labels: tuple[str, ...]
    clearance_mm: float
    beam_clearance_mm: float
    half_angle_deg: float
    elevation_range_deg: tuple[float, float] | None

    def __len__(self) -> int:
        return len(self.collision_margin_mm)

    def rows(self, index) -> CellCheck:
        """The verdicts of the poses ``index`` selects (a mask or indices), as a check of those."""
        arrays = {f.name: getattr(self, f.name)[index] for f in dataclasses.fields(self)
                  if isinstance(getattr(self, f.name), np.ndarray)}
        return dataclasses.replace(self, **arrays)

    @property
    def collision_free(self) -> np.ndarray:
        """C5 holds, shape (N,)."""
        return self.collision_margin_mm >= 0

    @property
    def in_sight(self) -> np.ndarray:
        """C6 holds, shape (N,)."""
        return self.sight_margin_mm >= 0

    @property
    def accepted(self) -> np.ndarray:
        """C7 holds (the SMR's acceptance and the tracker's elevation range), shape (N,)."""
        return (self.acceptance_margin_deg >= 0) & (self.elevation_margin_deg >= 0)

    @property
    def feasible(self) -> np.ndarray:
        """C5, C6 and C7 all hold, shape (N,)."""
        return self.collision_free & self.in_sight & self.accepted

    def failures(self, i: int) -> tuple[str, ...]:
        """What pose ``i`` (from 0) violates, one sentence per constraint, margins with units."""
        out = []
        if not self.collision_free[i]:
            a, b = (self._label(g) for g in self.collision_pair[i])
            gap = self.collision_margin_mm[i] + self.clearance_mm
            apart = f"are {gap:.1f} mm apart" if gap >= 0 else f"overlap by {-gap:.1f} mm"
            out.append(f"C5 collision: {a} and {b} {apart}, inside the {self.clearance_mm:g} mm "
                       f"clearance (margin {self.collision_margin_mm[i]:+.1f} mm)")
        if not self.in_sight[i]:
            gap = self.sight_margin_mm[i] + self.beam_clearance_mm
            what = self._label(self.sight_blocker[i])
            passes = f"passes {gap:.1f} mm from {what}" if gap > 0 else f"crosses {what}"
            out.append(f"C6 line of sight: the beam {passes}, inside its "
                       f"{self.beam_clearance_mm:g} mm clearance (margin "
                       f"{self.sight_margin_mm[i]:+.1f} mm)")
        if self.acceptance_margin_deg[i] < 0:
            out.append(f"C7 acceptance: the beam meets the SMR {self.incidence_deg[i]:.1f}° off its "
                       f"opening axis, beyond the {self.half_angle_deg:g}° half-angle (margin "
                       f"{self.acceptance_margin_deg[i]:+.1f}°)")
        if self.elevation_margin_deg[i] < 0:
            low, high = self.elevation_range_deg
            out.append(f"C7 tracker elevation: the beam's elevation {self.elevation_deg[i]:.1f}° is "
                       f"outside the tracker's range [{low:g}, {high:g}]° (margin "
                       f"{self.elevation_margin_deg[i]:+.1f}°)")
        return tuple(out)

    def refusal(self, i: int) -> str:
        """``"pose 3: C5 collision: …; C7 acceptance: …"``, or "" where pose ``i`` (from 0) holds."""
        failures = self.failures(i)
        return f"pose {i + 1}: " + "; ".join(failures) if failures else ""

    def refusals(self) -> tuple[str, ...]:
        """The refusal of every pose that violates a constraint."""
        return tuple(self.refusal(i) for i in np.flatnonzero(~self.feasible))

    def _label(self, geom: int) -> str:
        return self.labels[geom] if geom >= 0 else "(nothing in range)"
