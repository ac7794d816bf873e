"""How a campaign draws its simulated robot: which parameters deviate, and by how much."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from testbed.scenario.tracker import MM_PER_M, TRACKER_RANGE_MM, TrackerSpec
from testbed.setting_values import check_parameter_set, check_real, check_reals, is_real, refuse
from testbed.toml_io import toml_key

SPREAD_LIMIT = 10.0  # standard deviations a truth may lie off nominal; a normal draw beyond it has
# probability < 2e-23, so a truth (or a spread) beyond it is another robot or another unit


@dataclass(frozen=True)
class TruthSpec:
    """How a campaign draws its simulated robot (docs/scenarios.md, "Truth").

    Every value is checked when the object is built (InputError naming the ``[truth]`` key).

    Attributes:
        deviating: Geometric parameters that deviate from nominal (a named set, a ``+``-union or
            comma-free list understood by ``parameter_set``; no compliances); empty for a
            nominal geometry. On a robot that does not read it, the robot's identifiable
            geometric set (:func:`testbed.resolution.resolve`).
        length_std_mm: Standard deviation of length deviations, >= 0, in [mm].
        offset_std_rad: Standard deviation of joint zero offsets, >= 0, in [rad]
            (``offset_std_deg`` in TOML, in [deg]).
        compliances_rad_per_Nm: True joint compliances, one per joint (the KR 270's k1 ... k6),
            each >= 0 (0 is rigid), in [rad/(N*m)]; None (``[]`` in TOML) takes the model file's
            (docs/robot.md). :func:`testbed.resolution.resolve` checks the count against the
            robot.
        gravity: Whether the robot's own links weigh, with the cell's 5 kg calibration tool and
            the robot's weight compensator (off in Wu et al.; unmodelled unless ``[model]
            gravity`` is on too).
        registration_std_mm: Error of the tracker's registration, per axis of its position, >= 0,
            in [mm] (docs/cell.md: 10 mm); 0 places the tracker exactly where the scenario says.
        registration_std_rad: Error of its registration about each axis, >= 0, in [rad]
            (``registration_std_deg`` in TOML, in [deg]; docs/cell.md: 0.5°).
        smr_std_mm: Error of the SMR's centre on the tool, per axis, >= 0, in [mm]
            (docs/cell.md: 1 mm); 0 puts it exactly where the model file says.
        mass_scale: The truth's links and tool weigh this times their stated masses, > 0 (1: as
            stated; 1.1: 10 % heavier than the model's nominal masses); only with ``gravity``.
        transmission_error_arcsec: Spread of every joint's gear-transmission error, >= 0, in
            [arcsec]: the std of each harmonic's sine and cosine coefficient
            (:mod:`testbed.truth.transmission_error`); 0 for none.
    """

    deviating: str = "paper9"
    length_std_mm: float = 0.5
    offset_std_rad: float = field(default=float(np.deg2rad(0.05)),
                                  metadata=toml_key("offset_std_deg", degrees=True))
    compliances_rad_per_Nm: tuple[float, ...] | None = None
    gravity: bool = False
    registration_std_mm: float = 0.0
    registration_std_rad: float = field(default=0.0,
                                        metadata=toml_key("registration_std_deg", degrees=True))
    smr_std_mm: float = 0.0
    mass_scale: float = 1.0
    transmission_error_arcsec: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.deviating, str) or self.deviating.strip():
            deviating = check_parameter_set("[truth] deviating", self.deviating)
            if deviating is not None and deviating.mask("compliance").any():
                refuse("[truth] deviating", self.deviating,
                       f"lists compliances ({', '.join(deviating.compliances.names)})",
                       "set the true compliances with compliances_rad_per_Nm instead")
            if deviating is not None and deviating.mask("mass").any():
                refuse("[truth] deviating", self.deviating,
                       f"lists the masses' sag ({', '.join(deviating.masses.names)})",
                       "set the true masses with [truth] mass_scale instead")
        check_real("[truth] length_std_mm", self.length_std_mm, 0.0, unit="mm",
                   fix="give the spread of the length deviations (0 for none)")
        offset = self.offset_std_rad
        check_real("[truth] offset_std_deg", float(np.rad2deg(offset)) if is_real(offset) else offset,
                   0.0, unit="deg", fix="give the spread of the joint zero offsets (0 for none)")
        check_real("[truth] registration_std_mm", self.registration_std_mm, 0.0, unit="mm",
                   fix="give the spread of the tracker's registration error (0 for none)")
        angle = self.registration_std_rad
        check_real("[truth] registration_std_deg",
                   float(np.rad2deg(angle)) if is_real(angle) else angle, 0.0, 360.0, unit="deg",
                   fix="give the spread of the tracker's registration error (0 for none)")
        check_real("[truth] smr_std_mm", self.smr_std_mm, 0.0, unit="mm",
                   fix="give the spread of the SMR centre's error on the tool (0 for none)")
        check_real("[truth] mass_scale", self.mass_scale, 0.0, low_open=True,
                   fix="give the factor on the stated masses (1 for as stated, 1.1 for 10 % heavier)")
        if self.mass_scale != 1.0 and not self.gravity:
            refuse("[truth] mass_scale", self.mass_scale, "scales the masses of a truth without "
                   "gravity, whose links weigh nothing", "set [truth] gravity = true, or "
                   "mass_scale = 1")
        check_real("[truth] transmission_error_arcsec", self.transmission_error_arcsec, 0.0,
                   3600.0, unit="arcsec", fix="give the spread of the gears' angle errors in "
                   "arc-seconds (a few; 0 for none)")
        if self.compliances_rad_per_Nm is not None:
            k = check_reals("[truth] compliances_rad_per_Nm", self.compliances_rad_per_Nm, None,
                            "rad/(N*m)", "give one per joint (k1 ... k6 of the KR 270), or [] for "
                            "the model file's")
            if np.any(k < 0):
                refuse("[truth] compliances_rad_per_Nm", self.compliances_rad_per_Nm,
                       "has a negative compliance", "use 0 for a rigid joint")

    @property
    def misplaces_tracker(self) -> bool:
        """Whether the truth's tracker stands elsewhere than its nominal placement."""
        return self.registration_std_mm > 0 or self.registration_std_rad > 0

    def check_tracker_reach(self, tracker: TrackerSpec) -> None:
        """Refuse a registration spread that would draw the tracker beyond its range from the
        robot, before anything is planned: a head ``SPREAD_LIMIT`` spreads per axis (sqrt(3) of
        them in distance) from its nominal place must still be within ``TRACKER_RANGE_MM``.

        Raises:
            InputError: naming ``[truth] registration_std_mm``, how far it reaches and the fix.
        """
        reach_mm = float(np.linalg.norm(tracker.head_mm)
                         + SPREAD_LIMIT * np.sqrt(3.0) * self.registration_std_mm)
        if reach_mm > TRACKER_RANGE_MM:
            refuse("[truth] registration_std_mm", self.registration_std_mm,
                   f"lets the truth put the tracker up to {reach_mm / MM_PER_M:.0f} m from the "
                   f"robot's base ({SPREAD_LIMIT:g} spreads from [tracker] position_mm), beyond a "
                   f"laser tracker's range ({TRACKER_RANGE_MM / MM_PER_M:g} m)",
                   "give the registration's error in mm (docs/cell.md: 10 mm)")
