"""C7's margin in the planners' smooth penalty: the acceptance half-angle narrowed by z(p) σ per pose.

The exact check keeps each pose only where the real cell keeps it with ``[cell] keep_probability``
(:mod:`testbed.cell.margins`); a descent that pressed the SMR onto the nominal half-angle would
land on poses that check refuses. Its penalty therefore narrows the half-angle by z(p) σ̂, with σ̂
the standard deviation of the incidence angle in closed form from what the penalty already has:

- the tracker head's registration (σ_r per axis) and the SMR's centre (σ_s per axis) turn the beam
  of length L by σ_r / L and σ_s / L (of an isotropic error only the part across the beam turns
  it, and of that only the part in the plane of the beam and the opening axis changes the angle:
  |(I - b bᵀ) a| = sin θ cancels the 1/sin θ of dθ = -d(cos θ) / sin θ);
- a joint's zero offset (σ_o) moves the incidence by its column of d(cos θ)/dq, over sin θ;
- each deviating length (σ_l) moves the SMR by at most σ_l, across the beam: σ_l / L.

σ̂ is held constant in the gradient (the penalty steers, the exact check decides); a placement's
turn (a ``rot_`` parameter) is counted as the offset of its joint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import ndtri

from testbed.cell.margins import CellSpreads
from testbed.robot.robot_model import RobotModel


@dataclass(frozen=True, eq=False)  # holds arrays
class AcceptanceMargin:
    """What the penalty needs to narrow C7's half-angle.

    Attributes:
        half_angle_rad: The SMR's acceptance half-angle, in [rad].
        z: z(p) of ``[cell] keep_probability``.
        offset_std_rad: σ of each joint's zero (a turn of the distal chain), shape (n,), in [rad].
        shift_variance_mm2: σ_r² + σ_s² + Σ σ_l², the SMR's and the head's shifts, in [mm²].
    """

    half_angle_rad: float
    z: float
    offset_std_rad: np.ndarray
    shift_variance_mm2: float

    @classmethod
    def of(cls, robot: RobotModel, spreads: CellSpreads, half_angle_deg: float,
           keep_probability: float) -> AcceptanceMargin:
        offsets = np.zeros(robot.n_joints)
        shifts = spreads.registration_std_mm**2
        for name, std in zip(spreads.parameters, spreads.std, strict=True):
            spec = robot.parameters.spec(name)
            if spec.unit == "mm":
                shifts += std**2
            else:  # a zero offset, or a placement's turn counted as one
                offsets[spec.index] = np.hypot(offsets[spec.index], std)
        return cls(float(np.deg2rad(half_angle_deg)), float(ndtri(keep_probability)), offsets,
                   float(shifts))

    def cosine_limit(self, cosine: np.ndarray, dcos_dq: np.ndarray, beam_mm: np.ndarray):
        """cos(half-angle - z σ̂) per pose, shape (N,), from the incidence's cosine (N,), its
        joint derivative (N, n) and the beam's length (N,) [mm]."""
        sine = np.sqrt(np.maximum(1.0 - cosine**2, 1e-12))
        variance = self.shift_variance_mm2 / beam_mm**2 + np.sum(
            (dcos_dq * self.offset_std_rad) ** 2, axis=-1) / sine**2
        return np.cos(np.clip(self.half_angle_rad - self.z * np.sqrt(variance), 0.0, np.pi))
