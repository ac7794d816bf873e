"""C5-C7 at a batch of poses with their margins against the cell on the day, and the probabilities.

Each constraint's nominal margin m (:class:`~testbed.cell.cell_check.CellCheck`, at the pose as the
model predicts the arm will stand) and the standard deviation σ of its value in the cell as it will
be on the day (:mod:`testbed.cell.margins`) give, the error taken normal, the probability Φ(m/σ)
that the truth keeps it, and z(p) σ, the margin that keeping it with probability p needs.

The probability is per pose, not per plan: a pose the real cell loses is one measurement fewer
(the tour skips it, or the operator turns the SMR), and the count that matters is of pose-truths
kept. A pose keeps its constraints together with at least 1 - Σ (1 - Φ(m_c/σ_c)) over its
constraints (Boole's inequality, whatever their correlation), and a pose is kept with margin when
that bound reaches ``keep_probability``: where one constraint binds, that is m >= z(p) σ for it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import ndtr, ndtri

from testbed.cell.cell_check import CellCheck


@dataclass(frozen=True, eq=False)  # holds arrays
class MarginCheck:
    """C5-C7 at N poses against the cell on the day.

    Attributes:
        check: The nominal verdicts and margins at the poses.
        collision_std_mm: σ of C5's margin, shape (N,), in [mm].
        sight_std_mm: σ of C6's margin, shape (N,), in [mm].
        acceptance_std_deg: σ of C7's acceptance margin, shape (N,), in [deg].
        elevation_std_deg: σ of C7's elevation margin, shape (N,), in [deg] (0 without a range).
        keep_probability: The probability with which each pose must keep C5-C7.
    """

    check: CellCheck
    collision_std_mm: np.ndarray
    sight_std_mm: np.ndarray
    acceptance_std_deg: np.ndarray
    elevation_std_deg: np.ndarray
    keep_probability: float

    def __len__(self) -> int:
        return len(self.check)

    @property
    def z(self) -> float:
        """z(p), the standard normal quantile of ``keep_probability``."""
        return float(ndtri(self.keep_probability))

    def columns(self) -> tuple[tuple[str, np.ndarray, np.ndarray, str], ...]:
        """(constraint, nominal margin, σ, unit) of each constraint the cell checks."""
        c = self.check
        out = [("C5 collision", c.collision_margin_mm, self.collision_std_mm, "mm"),
               ("C6 line of sight", c.sight_margin_mm, self.sight_std_mm, "mm"),
               ("C7 acceptance", c.acceptance_margin_deg, self.acceptance_std_deg, "deg")]
        if c.elevation_range_deg is not None:
            out.append(("C7 elevation", c.elevation_margin_deg, self.elevation_std_deg, "deg"))
        return tuple(out)

    def probabilities(self) -> np.ndarray:
        """Φ(m/σ) per constraint of :meth:`columns`, shape (C, N): 1 or 0 where σ = 0."""
        return np.stack([_keeps(margin, std) for _, margin, std, _ in self.columns()])

    @property
    def pose_probability(self) -> np.ndarray:
        """A lower bound of the probability that each pose keeps all of C5-C7, shape (N,)."""
        return np.clip(1.0 - np.sum(1.0 - self.probabilities(), axis=0), 0.0, 1.0)

    @property
    def kept(self) -> np.ndarray:
        """Whether each pose keeps C5-C7 with ``keep_probability``, shape (N,)."""
        return self.pose_probability >= self.keep_probability

    def required_margins(self) -> np.ndarray:
        """z(p) σ per constraint of :meth:`columns`, shape (C, N), each in its unit."""
        return np.stack([self.z * std for _, _, std, _ in self.columns()])


def _keeps(margin: np.ndarray, std: np.ndarray) -> np.ndarray:
    """Φ(m/σ), and 1 or 0 where σ = 0 (a margin that cannot move)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(std > 0, margin / np.where(std > 0, std, 1.0), np.inf)
    return np.where(std > 0, ndtr(ratio), (margin >= 0).astype(float))
