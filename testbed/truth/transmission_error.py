"""Gear-transmission errors: each joint's true angle off its command by a few arc-seconds, periodically.

A joint's reducer does not turn its output by exactly the angle its motor turned divided by the
ratio: tooth-pitch errors, the eccentricity of the gears and bearings and the cycloid stage's
lobes make the output angle lag or lead by an error that repeats with the revolution of each
stage. The truth models it, per joint j, as a sum of harmonics of the joint's own angle q_j (the
model's, the angle between the two links the joint moves; [rad]):

    e_j(q_j) = Σ_h a_jh sin(n_h q_j) + b_jh cos(n_h q_j),

with the orders n_h = :data:`ORDERS`: once and twice per joint revolution (the output gear's and
bearing's eccentricity and ovality) and once per revolution of a gear stage that turns
:data:`STAGE_ORDER` times per joint revolution (the crankshafts of an RV reducer's cycloid stage;
the number is an assumption, ours: makers publish neither their stages' ratios nor their
transmission-error spectra). The link then sits at ``command + e(command)`` before its servo
spring and the loads act; e is a function of the command, not of the deflected angle, since the
motor's encoder, which the servo closes its loop on, sits before the reducer.

The coefficients are drawn once per truth, independently, a_jh, b_jh ~ N(0, s²) with s the
scenario's ``[truth] transmission_error_arcsec``: each harmonic with a uniform phase and an RMS
over the joint's revolution of s (its amplitude Rayleigh-distributed, mean s √(π/2)). Precision
reducers' catalogues (RV and strain-wave gears) state an angular transmission error of about an
arc-minute or less, peak to peak; the few arc-seconds here are what we assume remains after the
maker's mastering, the size issue 20 names for a real arm. The estimator's model has no such
term: it is an error the model lacks, seen in the residuals as a pose-dependent error of about a
hundredth of a millimetre per arc-second at a two-metre reach.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from testbed.errors import InputError

ARCSEC_RAD = np.pi / (180.0 * 3600.0)  # one arc-second in [rad]
STAGE_ORDER = 40  # a gear stage's revolutions per joint revolution (assumption, the module)
ORDERS = (1, 2, STAGE_ORDER)  # the harmonics' orders, cycles per joint revolution


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class TransmissionError:
    """The periodic angle error of every joint's reducer (the module).

    Attributes:
        orders: n_h, the harmonics' cycles per joint revolution, shape (h,), whole numbers >= 1.
        sine_rad: a_jh, shape (n, h), [rad].
        cosine_rad: b_jh, shape (n, h), [rad].
    """

    orders: tuple[int, ...]
    sine_rad: np.ndarray
    cosine_rad: np.ndarray

    def __post_init__(self) -> None:
        orders = tuple(self.orders)
        if not orders or any(isinstance(o, bool) or not isinstance(o, int) or o < 1
                             for o in orders):
            raise InputError(f"a transmission error's orders are whole cycles per revolution, "
                             f">= 1 (such as {list(ORDERS)}), got {list(orders)!r}")
        sine = np.asarray(self.sine_rad, dtype=float)
        cosine = np.asarray(self.cosine_rad, dtype=float)
        if sine.ndim != 2 or sine.shape[1] != len(orders) or cosine.shape != sine.shape:
            raise InputError(f"a transmission error needs sine and cosine coefficients of shape "
                             f"(joints, {len(orders)}), one per joint and order; got "
                             f"{sine.shape} and {cosine.shape}")
        if not (np.all(np.isfinite(sine)) and np.all(np.isfinite(cosine))):
            raise InputError("a transmission error's coefficients contain NaN or inf")
        object.__setattr__(self, "orders", orders)
        object.__setattr__(self, "sine_rad", sine)
        object.__setattr__(self, "cosine_rad", cosine)

    @classmethod
    def draw(cls, rng: np.random.Generator, n_joints: int, std_rad: float,
             orders: tuple[int, ...] = ORDERS) -> TransmissionError:
        """Coefficients ~ N(0, std_rad²), the sines of every joint first, then the cosines."""
        shape = (n_joints, len(orders))
        sine = std_rad * rng.standard_normal(shape)
        return cls(orders, sine, std_rad * rng.standard_normal(shape))

    @property
    def n_joints(self) -> int:
        return self.sine_rad.shape[0]

    def angle_error_rad(self, q_rad: np.ndarray) -> np.ndarray:
        """e(q) of each joint at commands q, shape (m, n) as q, in [rad]."""
        phase = np.asarray(q_rad, dtype=float)[..., None] * np.asarray(self.orders, dtype=float)
        return np.sum(self.sine_rad * np.sin(phase) + self.cosine_rad * np.cos(phase), axis=-1)

    @property
    def rms_rad(self) -> np.ndarray:
        """Each joint's RMS error over a revolution, √(Σ_h (a² + b²) / 2), shape (n,), [rad]."""
        return np.sqrt(np.sum(self.sine_rad**2 + self.cosine_rad**2, axis=1) / 2.0)

    def to_dict(self) -> dict:
        return {"orders_per_rev": list(self.orders),
                "sine_rad": self.sine_rad.tolist(), "cosine_rad": self.cosine_rad.tolist()}

    @classmethod
    def from_dict(cls, data, n_joints: int, source: str) -> TransmissionError:
        """Read :meth:`to_dict`'s layout for a robot of ``n_joints``; InputError naming what is
        wrong."""
        keys = ("orders_per_rev", "sine_rad", "cosine_rad")
        if not isinstance(data, dict) or set(data) != set(keys):
            raise InputError(f"{source}: 'transmission_error' must be an object with the keys "
                             f"{', '.join(keys)}, got {data!r}")
        try:
            error = cls(tuple(data["orders_per_rev"]), np.array(data["sine_rad"], dtype=float),
                        np.array(data["cosine_rad"], dtype=float))
        except (TypeError, ValueError, InputError) as exc:
            raise InputError(f"{source}: 'transmission_error': {exc}") from None
        if error.n_joints != n_joints:
            raise InputError(f"{source}: 'transmission_error' has coefficients for "
                             f"{error.n_joints} joints; the robot has {n_joints}")
        return error
