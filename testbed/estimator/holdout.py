"""Held-out measurements: the check a calibration engineer makes on poses the fit did not see.

Some of the m measurements are kept back, the parameters are identified from the others, and the
identified model predicts the kept-back ones; their residuals (measured − predicted, in the
measurements' frame) show the model's error at poses it was not fitted to, noise included.

Which rows are kept back (:class:`Folds`, one :class:`Fold` per set held out together):

- by rows (``identify --holdout N``, :func:`holdout_rows`): spread evenly through the file, row
  ⌊(i + ½) m / n⌋ (counted from 0) for i = 0 … n − 1: every k-th row from the middle of the first
  k when n = m / k. A file's order usually follows the plan or the cell's sweep, so the last n rows
  would be one corner of the workspace; spread rows cover it as the fitted ones do. With a seed, n
  rows drawn at random instead (``numpy.random.default_rng(seed)``, without replacement).
- by blocks (``--holdout-by COLUMN``): leave-one-block-out. A column of the file labels the rows
  (the sweep, the day, the tracker station); each block is held out in turn, in the order the
  blocks first appear, and the others fitted. On axis-by-axis sweeps this asks whether the model
  fitted to the other sweeps predicts a whole sweep it never saw, where drawn rows sit between
  fitted neighbours of their own sweep.
- k-fold (``--folds K``): every row held out once, in K folds. The poses are dealt in turn, pose
  i to fold i mod K, in the order they first appear in the file or, with a seed, in an order drawn
  with it (``default_rng(seed).permutation(poses)``), and every row goes with its pose
  (:func:`pose_numbers`: the rows of one pose and load, its targets and repeats, are held out
  together; a fit that sees the pose through another SMR has taken up part of that pose's own
  error, and its held-out residual would understate the error at a new pose). With one row a
  pose, pose i is row i. With a block column the deal goes block by block, so that every fold
  holds ⌊b/K⌋ or ⌈b/K⌉ of the b poses of every block (stratified) and every fold's fit still
  sees every sweep. Folds are never contiguous runs of the file: on sweep data those are
  whole sweep ends, an extrapolation that the block holdout asks for by name.

All three are deterministic: a seed in, the same folds out.

What the fit predicts for a held-out row i: its residual has the covariance

    C_i = s² Σ_i + J_i Σ_θ J_iᵀ,

the tracker's noise Σ_i (σ² I, or the range-dependent model along the row's beam) and the
estimate's error carried to the pose: J_i = ∂p/∂X of the fit's own model (its frame and arm weight)
at the estimate and the row's pose and load, Σ_θ the fit's covariance (Wu et al. eq. 11). s is the
factor the fit's covariance carries on the stated noise (``covariance_scale`` of the
identification): 1 with the stated σ, σ̂/σ when the covariance is scaled by the residuals
(``--covariance scaled``, the default with ``--accept-residuals``), so that the noise and the
estimate's error are predicted at one noise level.
Reported beside the held-out RMS √(mean ‖r_i‖²) [mm]: the predicted RMS √(mean trace C_i) [mm],
and the RMS of the normalised errors r_ic / √(C_i,cc) over the 3n held-out coordinates. That is
about 1 when the fit's error model holds (3n·RMS² is then close to χ² with 3n degrees of freedom:
exactly so were the coordinates independent; they correlate a little, within a row through
J_i Σ_θ J_iᵀ and the beam, across folds through shared training rows), hence
:meth:`HoldoutResiduals.interval`; residuals five times the stated σ give about 5.

When the residuals are correlated (the errors a model lacks, such as a gear's, repeat along a
sweep whose other joints stand still), σ̂ still measures the noise and the model's error at a
pose, but Σ_θ = s² (Jᵀ W J)⁻¹ understates the estimate's error, which such errors move together:
by the design effect of a clustered sample, λ² = 1 + (c − 1) ρ for clusters of c rows correlated
by ρ. The folds measure it: for fold f, λ²_f ≥ 1 is the factor on J_i Σ_θ J_iᵀ that makes the
normalised RMS of the *other* fitted folds 1 (held at 1 where they need none), and fold f's
errors are normalised by

    C_i' = s² Σ_i + λ²_f J_i Σ_θ J_iᵀ,

a prediction made without fold f's own residuals (:attr:`CrossValidation.inflated`; scaled
covariances and three or more fitted folds only: with the stated σ the noise itself is what is
missing, and a single other fold is one sample of λ). On k-fold checks, whose fits see every
sweep, λ² stays nearer 1; leaving out whole sweeps it is the error model's correction for poses
the fit did not see.

The held-out rows of new poses also measure the model's error at a new pose beyond the
tracker's noise and the estimate's error, τ (:mod:`~testbed.estimator.model_error`,
:func:`model_error_of`), which ``identify`` records for ``predict``.

A fold whose other rows cannot identify the parameter set (a sweep that alone sees some
combination, or too few rows left) is not fitted but reported by name with the combinations the
others do not see (:class:`UnfittedFold`); the pooled numbers say which folds they cover.

Long because the three ways of holding out share one fitter, one residual type and the pooling
and inflation of their folds, which a reader follows best in one place.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import brentq
from scipy.stats import chi2

from testbed.errors import (
    ConvergenceError,
    IdentifiabilityError,
    InputError,
    PlausibilityWarning,
    did_you_mean,
)
from testbed.estimator.arm_weight import ArmWeight
from testbed.estimator.estimator_model import EstimatorModel
from testbed.estimator.identification import IdentificationResult, identify
from testbed.estimator.identified_model import IdentifiedModel
from testbed.estimator.information import MAX_CONDITION, check_identifiability
from testbed.estimator.measurement_frame import MeasurementFrame
from testbed.estimator.model_error import ModelError, model_error_variance_mm2
from testbed.estimator.weighting import whiten, whitening_at
from testbed.pose_set import PoseSet, measurement_columns, read_measurements
from testbed.robot.robot_model import RobotModel
from testbed.robot.wrench import Wrench
from testbed.scenario.scenario_on_robot import ScenarioOnRobot
from testbed.scenario.tracker import TrackerNoise
from testbed.table_io import read_table

AXES = "xyz"
INTERVAL_LEVEL = 0.95  # the normalised RMS's interval holds it this often when the model is right


def holdout_rows(m: int, n: int, seed: int | None = None) -> np.ndarray:
    """The rows kept back (counted from 0, increasing), shape (n,); see the module."""
    if seed is not None:
        return np.sort(np.random.default_rng(seed).choice(m, size=n, replace=False))
    return ((np.arange(n) + 0.5) * m / n).astype(int)


def pose_numbers(experiments: PoseSet) -> np.ndarray:
    """Each row's pose, numbered from 0 in the order the poses first appear, shape (m,): rows of
    the same joint angles and load (the targets of one pose, its repeats) share a number."""
    poses = np.hstack([experiments.q_rad, experiments.wrench.as_array])
    _, first, inverse = np.unique(poses, axis=0, return_index=True, return_inverse=True)
    rank = np.empty(len(first), dtype=int)
    rank[np.argsort(first)] = np.arange(len(first))
    return rank[inverse.ravel()]


def check_holdout(m: int, n: int, p: int) -> None:
    """Refuse keeping back ``n`` of ``m`` measurements when the rest cannot identify p parameters.

    Three coordinates a measurement: the fit needs 3 (m − n) ≥ p.

    Raises:
        InputError: n < 1, n ≥ m, or too few measurements left, saying how many may be kept back.
    """
    needed = math.ceil(p / 3)
    most = m - needed
    if 1 <= n <= most:
        return
    if most < 1:
        raise InputError(f"the {m} measurements are too few to keep any back: the {p} parameters "
                         f"need {needed} of them (3 coordinates each) for the fit; measure more "
                         f"poses to check the calibration on")
    if n < 1:
        raise InputError(f"keep back at least 1 measurement, not {n} (at most {most} of {m})")
    raise InputError(f"keeping back {n} of the {m} measurements leaves {max(m - n, 0)} "
                     f"({3 * max(m - n, 0)} coordinates) for the {p} parameters; the fit needs at "
                     f"least {needed}: keep back at most {most}")


def _check_folds(m: int, k: int) -> None:
    """Refuse a k-fold check of ``m`` measurements in ``k`` folds unless 2 ≤ k ≤ m.

    Raises:
        InputError: naming K and the range it must be in.
    """
    if k < 2:
        raise InputError(f"k-fold needs at least 2 folds, not {k}: each fold is predicted by the "
                         f"fit to the others; give K from 2 to {m} (or keep one set of rows back "
                         f"with --holdout N)")
    if k > m:
        raise InputError(f"{k} folds of {m} measurements would leave folds empty: give K from 2 to "
                         f"{m} (K = {m} holds out one measurement at a time)")


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class Fold:
    """Rows held out together.

    Attributes:
        label: What they are, for the reports: ``rows``, ``sweep = j2``, ``fold 3 of 5``.
        rows: Their rows in the measurements, counted from 0, increasing, shape (n,).
    """

    label: str
    rows: np.ndarray


@dataclass(frozen=True, eq=False)
class Folds:
    """How the rows are held out: the folds and, in words, the rule that made them (the module)."""

    folds: tuple[Fold, ...]
    how: str

    @classmethod
    def of_rows(cls, m: int, n: int, seed: int | None = None) -> Folds:
        """One fold of ``n`` rows, spread evenly or drawn with ``seed`` (:func:`holdout_rows`)."""
        how = "spread evenly" if seed is None else f"drawn with seed {seed}"
        return cls((Fold("rows", holdout_rows(m, n, seed)),), how)

    @classmethod
    def of_blocks(cls, blocks: np.ndarray, column: str) -> Folds:
        """One fold per value of the block column (leave-one-block-out), in order of appearance.

        Args:
            blocks: Each row's block label, shape (m,), strings.
            column: The column's name.

        Raises:
            InputError: fewer than two blocks.
        """
        values = list(dict.fromkeys(blocks))
        if len(values) < 2:
            raise InputError(f"column {column!r} holds one block ({values[0]!r} on every row): "
                             f"leaving it out leaves nothing to fit; label the rows' blocks (the "
                             f"sweep, the day) with at least two values, or check by rows "
                             f"(--holdout N) or folds (--folds K)")
        folds = tuple(Fold(f"{column} = {value}", np.flatnonzero(blocks == value))
                      for value in values)
        return cls(folds, f"leave-one-block-out by {column!r}, {len(values)} blocks")

    @classmethod
    def k_fold(cls, m: int, k: int, seed: int | None = None, blocks: np.ndarray | None = None,
               column: str | None = None, poses: np.ndarray | None = None) -> Folds:
        """``k`` folds of the ``m`` rows, their poses dealt in turn (the module), stratified by
        ``blocks``.

        Args:
            poses: Each row's pose number (:func:`pose_numbers`), shape (m,); None: every row
                its own pose.

        Raises:
            InputError: k < 2 or k more than the poses (:func:`_check_folds`).
        """
        poses = np.arange(m) if poses is None else np.asarray(poses)
        n = int(poses.max()) + 1 if m else 0
        _check_folds(n, k)
        order = np.arange(n) if seed is None else np.random.default_rng(seed).permutation(n)
        if blocks is not None:
            first = {value: i for i, value in enumerate(dict.fromkeys(blocks))}
            codes = np.empty(n, dtype=int)
            codes[poses[::-1]] = [first[value] for value in blocks[::-1]]  # a pose's first row's
            order = order[np.argsort(codes[order], kind="stable")]
        fold_of = np.empty(n, dtype=int)
        fold_of[order] = np.arange(n) % k
        folds = tuple(Fold(f"fold {i + 1} of {k}", np.flatnonzero(fold_of[poses] == i))
                      for i in range(k))
        dealt = "in the file's order" if seed is None else f"in an order drawn with seed {seed}"
        strata = "" if blocks is None else f", stratified by {column!r} (every fold a share of " \
                                           f"every block)"
        unit = "rows" if n == m else f"poses ({n}, every row with its pose)"
        return cls(folds, f"{k}-fold, {unit} dealt in turn {dealt}{strata}")


def read_blocks(measurements: pd.DataFrame | str | Path, robot: RobotModel, column: str | None,
                allow_extra: bool = False) -> tuple[pd.DataFrame, np.ndarray | None]:
    """The measurements without their block column, and each row's block label, shape (m,).

    The column is allowed by its name (:func:`~testbed.pose_set.measurement_columns`' ``labels``);
    the rest of the table is checked as :func:`~testbed.pose_set.read_measurements` checks it.
    Without a column: the table, checked, and no labels.

    Raises:
        InputError: a column the measurements use, a column the table lacks (naming those it
            has), an empty label, or what the measurement reader refuses.
    """
    if column is None:
        return _table(measurements, robot, allow_extra), None
    known = measurement_columns(robot)
    if column in known:
        raise InputError(f"--holdout-by {column}: {column!r} is a measurement column, not a block "
                         f"label; add a column of your own that names each row's block (a sweep "
                         f"or day column) and hold out by it")
    source = "measurements" if isinstance(measurements, pd.DataFrame) else str(measurements)
    header = measurements.columns if isinstance(measurements, pd.DataFrame) else read_table(
        measurements, "measurement", measurement_columns(robot, (column,)), True).columns
    if column not in header:  # before the other columns are judged: a mistyped name is the news
        own = [str(name) for name in header if name not in known]
        has = f"its own columns are {', '.join(own)}" if own else "it has no column of its own"
        raise InputError(f"{source}: no block column {column!r} to hold out by"
                         f"{did_you_mean(column, own)} ({has}); add a column that names each "
                         f"row's block (sweep, day) or give --holdout-by the name it has")
    table = _table(measurements, robot, allow_extra, (column,))
    labels = np.array([str(value).strip() for value in table[column]], dtype=object)
    if np.any(labels == ""):
        row = int(np.flatnonzero(labels == "")[0])
        raise InputError(f"{source}: row {row + 1}, column {column}: the block label is empty; "
                         f"name the block of every row")
    return table.drop(columns=[column]), labels


def _table(measurements, robot: RobotModel, allow_extra: bool,
           labels: tuple[str, ...] = ()) -> pd.DataFrame:
    """The measurement table, checked by the measurement reader (its refusals name the file)."""
    read_measurements(measurements, robot, allow_extra, labels)
    if isinstance(measurements, pd.DataFrame):
        return measurements
    return read_table(measurements, "measurement", measurement_columns(robot, labels), allow_extra)


def _normalised_rms_interval(coordinates: int, level: float = INTERVAL_LEVEL) -> tuple[float, float]:
    """The range holding the normalised RMS of ``coordinates`` errors with probability ``level``
    when they are standard normal: √(χ²_q(N) / N) at q = (1 ∓ level) / 2, N the coordinates."""
    tail = (1.0 - level) / 2.0
    low, high = chi2.ppf([tail, 1.0 - tail], coordinates)
    return float(np.sqrt(low / coordinates)), float(np.sqrt(high / coordinates))


@dataclass(frozen=True)
class HoldoutResiduals:
    """The residuals of the measurements kept back, and what the fit predicts for them.

    Attributes:
        rows: Their rows in the measurements, counted from 0, shape (n,).
        experiments: Their poses and loads.
        residuals_mm: Measured − predicted, shape (n, 3), in the measurements' frame, [mm].
        predicted_covariance_mm2: C_i of each (the module), shape (n, 3, 3), [mm²].
        repeated: How many of them repeat a pose (and load) that the fit saw: their residuals
            show the tracker's noise, not the model's error at a new pose.
        label: The fold they are (``rows`` for one set kept back).
        noise_scale: s of C_i (the module), 1 for the stated σ.
        estimate_covariance_mm2: The estimate's part of C_i, J_i Σ_θ J_iᵀ, shape (n, 3, 3),
            [mm²] (None: not kept apart).
        basis: The fit's covariance, ``stated`` or ``scaled``.
        inflation: λ² of the module, the factor on the estimate's part already in
            ``predicted_covariance_mm2`` (1: the fit's own covariance).
        new_pose: Which rows hold a pose (and load) the fit did not see, shape (n,), bool
            (None: not known, every row taken as new).
    """

    rows: np.ndarray
    experiments: PoseSet
    residuals_mm: np.ndarray
    predicted_covariance_mm2: np.ndarray
    repeated: int = 0
    label: str = "rows"
    noise_scale: float = 1.0
    estimate_covariance_mm2: np.ndarray | None = None
    basis: str = "stated"
    inflation: float = 1.0
    new_pose: np.ndarray | None = None

    @classmethod
    def joined(cls, parts: tuple[HoldoutResiduals, ...], label: str) -> HoldoutResiduals:
        """The residuals of several folds as one set (``noise_scale``: the largest of theirs; each
        row's covariance keeps its own fold's)."""
        targets = [part.experiments.target for part in parts]
        poses = PoseSet(np.vstack([part.experiments.q_rad for part in parts]),
                        Wrench.from_array(np.vstack([part.experiments.wrench.as_array
                                                     for part in parts])),
                        None if all(t is None for t in targets) else np.concatenate(
                            [part.experiments.targets_measured for part in parts]))
        estimate = [part.estimate_covariance_mm2 for part in parts]
        bases = {part.basis for part in parts}
        new = [part.new_pose for part in parts]
        return cls(np.concatenate([part.rows for part in parts]), poses,
                   np.vstack([part.residuals_mm for part in parts]),
                   np.vstack([part.predicted_covariance_mm2 for part in parts]),
                   sum(part.repeated for part in parts), label,
                   max(part.noise_scale for part in parts),
                   None if any(e is None for e in estimate) else np.vstack(estimate),
                   bases.pop() if len(bases) == 1 else "mixed",
                   max(part.inflation for part in parts),
                   None if any(n is None for n in new) else np.concatenate(new))

    def inflated_by(self, inflation: float) -> HoldoutResiduals:
        """These residuals with the estimate's part of C_i multiplied by ``inflation`` (λ²)."""
        if self.estimate_covariance_mm2 is None:
            raise ValueError("these held-out residuals do not keep the estimate's covariance apart")
        covariance = self.predicted_covariance_mm2 + (inflation - self.inflation) \
            * self.estimate_covariance_mm2
        return dataclasses.replace(self, predicted_covariance_mm2=covariance,
                                   inflation=float(inflation))

    def new_pose_terms(self, within: np.ndarray | None = None
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The rows of new poses' residuals r [mm], the tracker's noise as stated σ² Σ_i and the
        fit's own estimate error J Σ Jᵀ (λ² = 1) [mm²], for :func:`model_error_of`; only the
        measurements' rows ``within`` (counted from 0) when given; None when the estimate's
        part is not kept apart."""
        if self.estimate_covariance_mm2 is None:
            return None
        new = np.ones(len(self.rows), dtype=bool) if self.new_pose is None else self.new_pose
        if within is not None:
            new = new & np.isin(self.rows, within)
        estimate = self.estimate_covariance_mm2[new]
        noise = (self.predicted_covariance_mm2[new] - self.inflation * estimate) \
            / self.noise_scale**2
        return self.residuals_mm[new], noise, estimate

    @property
    def distances_mm(self) -> np.ndarray:
        """|residual| of each, shape (n,), in [mm]."""
        return np.linalg.norm(self.residuals_mm, axis=1)

    @property
    def rms_mm(self) -> float:
        """RMS of the distances, in [mm]."""
        return float(np.sqrt(np.mean(self.distances_mm**2)))

    @property
    def max_mm(self) -> float:
        """The largest distance, in [mm]."""
        return float(np.max(self.distances_mm))

    @property
    def rms_axis_mm(self) -> np.ndarray:
        """RMS of each coordinate's residual, shape (3,), in [mm]."""
        return np.sqrt(np.mean(self.residuals_mm**2, axis=0))

    @property
    def max_axis_mm(self) -> np.ndarray:
        """The largest |residual| of each coordinate, shape (3,), in [mm]."""
        return np.max(np.abs(self.residuals_mm), axis=0)

    @property
    def predicted_std_mm(self) -> np.ndarray:
        """√(C_i,cc), the predicted std of each residual coordinate, shape (n, 3), in [mm]."""
        return np.sqrt(np.diagonal(self.predicted_covariance_mm2, axis1=1, axis2=2))

    @property
    def predicted_rms_mm(self) -> float:
        """√(mean trace C_i), the RMS distance the fit predicts for these rows, in [mm]."""
        return float(np.sqrt(np.mean(np.trace(self.predicted_covariance_mm2, axis1=1, axis2=2))))

    @property
    def normalised(self) -> np.ndarray:
        """Each residual coordinate over its predicted std, shape (n, 3)."""
        return self.residuals_mm / self.predicted_std_mm

    @property
    def normalised_rms(self) -> float:
        """RMS of :attr:`normalised` over the 3n coordinates: about 1 when the model holds."""
        return float(np.sqrt(np.mean(self.normalised**2)))

    @property
    def interval(self) -> tuple[float, float]:
        """Where :attr:`normalised_rms` lies with probability ``INTERVAL_LEVEL`` if the model holds."""
        return _normalised_rms_interval(self.residuals_mm.size)

    def to_frame(self, robot: RobotModel) -> pd.DataFrame:
        """One row per kept-back measurement: ``row`` (the measurements' row, from 1 after the
        header), the pose columns, ``residual_x_mm … residual_z_mm``, ``residual_mm``, the
        predicted std ``predicted_std_x_mm …`` and the normalised errors ``normalised_x …``."""
        table = self.experiments.to_frame(robot)
        table.insert(0, "row", self.rows + 1)
        for axis, values in zip(AXES, self.residuals_mm.T, strict=True):
            table[f"residual_{axis}_mm"] = values
        table["residual_mm"] = self.distances_mm
        for axis, values in zip(AXES, self.predicted_std_mm.T, strict=True):
            table[f"predicted_std_{axis}_mm"] = values
        for axis, values in zip(AXES, self.normalised.T, strict=True):
            table[f"normalised_{axis}"] = values
        return table


@dataclass(frozen=True, eq=False)
class UnfittedFold:
    """A fold whose other rows could not be fitted.

    Attributes:
        fold: The fold.
        reason: Why, in words.
        unseen: The parameter combinations the other rows do not see, named as
            :func:`~testbed.estimator.information.check_identifiability` names them.
    """

    fold: Fold
    reason: str
    unseen: tuple[str, ...] = ()


@dataclass(frozen=True, eq=False)
class CrossValidation:
    """Every fold held out in turn: the residuals of those fitted and the folds that could not be.

    Attributes:
        how: The rule that made the folds, in words.
        fitted: The held-out residuals of each fold whose other rows were fitted.
        unfitted: The folds whose other rows could not be fitted.
        m: The number of measurements.
        labels: Every fold's label, in the folds' order.
        warned: The folds whose fit warned that its residuals exceed the noise model.
    """

    how: str
    fitted: tuple[HoldoutResiduals, ...]
    unfitted: tuple[UnfittedFold, ...]
    m: int
    labels: tuple[str, ...] = ()
    warned: tuple[str, ...] = ()

    @property
    def pooled(self) -> HoldoutResiduals | None:
        """The held-out residuals of every fitted fold as one set; None if no fold was fitted."""
        return HoldoutResiduals.joined(self.fitted, "pooled") if self.fitted else None

    @property
    def inflations(self) -> tuple[float, ...] | None:
        """λ²_f of each fitted fold, from the other fitted folds' residuals (the module); None
        unless the fits' covariances are scaled and three or more folds were fitted."""
        if len(self.fitted) < _MIN_FOLDS_FOR_INFLATION or any(
                part.basis != "scaled" or part.estimate_covariance_mm2 is None
                for part in self.fitted):
            return None
        return tuple(_inflation(self.fitted[:i] + self.fitted[i + 1:])
                     for i in range(len(self.fitted)))

    @property
    def inflated(self) -> HoldoutResiduals | None:
        """The pooled residuals, each fold's C_i with its estimate's part times λ²_f (the
        module); None where :attr:`inflations` is."""
        factors = self.inflations
        if factors is None:
            return None
        return HoldoutResiduals.joined(tuple(part.inflated_by(factor) for part, factor
                                             in zip(self.fitted, factors, strict=True)),
                                       "pooled, inflated")

    def model_error(self, within: np.ndarray | None = None, which: str = ""
                    ) -> ModelError | None:
        """τ from every fitted fold's rows of new poses (:func:`model_error_of`), those among
        the measurements' rows ``within`` (counted from 0; ``which`` says what they are) when
        given; None where none was fitted or none holds a new pose."""
        folds = len(self.fitted) + len(self.unfitted)
        rows = f"; the rows {which}" if which else ""
        return model_error_of(self.fitted, f"{self.how}; {len(self.fitted)} of {folds} folds "
                                           f"fitted{rows}", within)

    def to_frame(self, robot: RobotModel) -> pd.DataFrame:
        """The fitted folds' :meth:`HoldoutResiduals.to_frame`, with a ``fold`` column, the
        fold's ``noise_scale`` (s) and, where :attr:`inflations` exist, its ``inflation`` (λ²_f)
        and the errors normalised by C_i' (``normalised_inflated_x`` …)."""
        factors = self.inflations
        parts = []
        for i, fold in enumerate(self.fitted):
            part = fold.to_frame(robot)
            part.insert(1, "fold", fold.label)
            part["noise_scale"] = fold.noise_scale
            if factors is not None:
                part["inflation"] = factors[i]
                for axis, values in zip(AXES, fold.inflated_by(factors[i]).normalised.T,
                                        strict=True):
                    part[f"normalised_inflated_{axis}"] = values
            parts.append(part)
        return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=["row"])


_MIN_FOLDS_FOR_INFLATION = 3  # a fold's λ² from at least two others


def model_error_of(parts: tuple[HoldoutResiduals, ...], source: str,
                   within: np.ndarray | None = None) -> ModelError | None:
    """τ (:mod:`~testbed.estimator.model_error`) from the held-out rows of new poses of these
    parts (those among the measurements' rows ``within`` when given), each row's noise with its
    own fold's s; its source names ``source`` and the rows it rests on. None when no row holds
    a new pose."""
    terms = [part.new_pose_terms(within) for part in parts]
    if not terms or any(t is None for t in terms) or not sum(len(t[0]) for t in terms):
        return None
    residuals, noise, estimate = (np.concatenate(column) for column in zip(*terms, strict=True))
    return ModelError(math.sqrt(model_error_variance_mm2(residuals, noise, estimate)),
                      f"{source}; {len(residuals)} held-out measurements of new poses")


def _inflation(parts: tuple[HoldoutResiduals, ...]) -> float:
    """λ² ≥ 1 on the estimate's part of C_i that makes these residuals' normalised RMS 1 (1
    where it already is at most 1): mean r²/(n + λ² e) falls as λ² grows, so the root is one."""
    r2 = np.concatenate([part.residuals_mm.ravel()**2 for part in parts])
    diagonal = [(np.diagonal(part.predicted_covariance_mm2, axis1=1, axis2=2),
                 np.diagonal(part.estimate_covariance_mm2, axis1=1, axis2=2)) for part in parts]
    estimate = np.concatenate([e.ravel() / part.inflation
                               for (_, e), part in zip(diagonal, parts, strict=True)])
    noise = np.concatenate([(c - e).ravel() for c, e in diagonal])

    def excess(factor: float) -> float:
        return float(np.mean(r2 / (noise + factor * estimate))) - 1.0

    if excess(1.0) <= 0 or not np.any(estimate > 0):
        return 1.0
    high = 2.0
    while excess(high) > 0 and high < 1e12:
        high *= 4.0
    return float(brentq(excess, 1.0, high, xtol=1e-10, rtol=1e-10))


class _FoldFitter:
    """The fits of one table's rows without each fold, and their predictions for the fold."""

    def __init__(self, table: pd.DataFrame, scenario: ScenarioOnRobot, allow_extra: bool,
                 options: dict):
        self.table, self.scenario, self.allow_extra, self.options = table, scenario, allow_extra, \
            options
        self.experiments, self.measured, _ = read_measurements(table, scenario.robot, allow_extra)
        sigma = options.get("sigma_mm")  # as identify's noise: the scenario's unless given
        self.noise = scenario.noise if sigma is None else TrackerNoise(float(sigma))
        self.frame = MeasurementFrame.of(scenario.tracker)
        self.model = options.get("model")
        if self.model is None:  # identify's own model of the scenario
            self.model = EstimatorModel.nominal(scenario.parameters, scenario.robot,
                                                frame=self.frame,
                                                weight=ArmWeight.of(scenario.model, scenario.robot))

    def others(self, fold: Fold) -> np.ndarray:
        return np.setdiff1d(np.arange(len(self.experiments)), fold.rows)

    def unseen(self, fold: Fold) -> tuple[str, ...]:
        """What the other rows do not see at the nominal model (as identify checks it); ()
        when they identify the set."""
        rows = self.others(fold)
        part = self.experiments.rows(rows)
        _, jac = self.model.predict_with_jacobian(np.zeros(len(self.model.parameters)),
                                                  part.q_rad, part.wrench, part.target)
        weights = whitening_at(self.noise, self.frame.beam_mm(self.measured[rows]))
        try:
            check_identifiability(whiten(jac, weights), self.model.parameters,
                                  self.options.get("max_condition", MAX_CONDITION))
        except IdentifiabilityError as error:
            return error.combinations
        return ()

    def fit(self, fold: Fold) -> IdentificationResult:
        """The identification from the other rows."""
        rows = self.others(fold)
        return identify(self.table.iloc[rows].reset_index(drop=True), self.scenario,
                        allow_extra=self.allow_extra, **self.options)

    def held_out(self, result: IdentificationResult, fold: Fold) -> HoldoutResiduals:
        """The fold's residuals under the fit ``result`` and their predicted covariance."""
        rows = fold.rows
        part = self.experiments.rows(rows)
        predicted, jac = self.model.predict_with_jacobian(result.estimate, part.q_rad,
                                                          part.wrench, part.target)
        scale = result.covariance_scale
        estimate = jac @ result.covariance @ np.swapaxes(jac, -1, -2)
        covariance = (scale**2 * self.noise.covariance_mm2(self.frame.beam_mm(self.measured[rows]))
                      + estimate)
        poses = np.hstack([self.experiments.q_rad, self.experiments.wrench.as_array])
        fitted = poses[self.others(fold)]
        seen = np.array([bool(np.any(np.all(fitted == poses[row], axis=1))) for row in rows])
        return HoldoutResiduals(rows, part,
                                self.measured[rows] - predicted, covariance, int(seen.sum()),
                                fold.label, scale, estimate, result.covariance_basis,
                                new_pose=~seen)


def identify_with_holdout(measurements: pd.DataFrame | str | Path, scenario: ScenarioOnRobot,
                          n: int, seed: int | None = None, allow_extra: bool = False, **options
                          ) -> tuple[IdentificationResult, IdentifiedModel, HoldoutResiduals]:
    """Identify from all measurements but ``n`` kept back, and the residuals of those.

    Args:
        measurements: The table or its CSV file, as :func:`identify` reads it.
        scenario: The scenario, resolved on the robot, whose parameters are identified.
        n: How many measurements to keep back (:func:`holdout_rows` says which).
        seed: Draw them at random with this seed instead of spreading them.
        allow_extra: Ignore columns the measurements do not use.
        **options: Passed on to :func:`identify` (``method``, ``sigma_mm``, ``accept_residuals``…).

    Returns:
        ``(result, model, holdout)``: the identification from the rest, its
        :class:`IdentifiedModel`, and the :class:`HoldoutResiduals`.

    Raises:
        InputError: what :func:`identify` refuses, and an ``n`` :func:`check_holdout` refuses.
        IdentifiabilityError: the rest cannot identify the set, naming what it does not see.
    """
    fitter = _FoldFitter(_table(measurements, scenario.robot, allow_extra), scenario, allow_extra,
                         options)
    m = len(fitter.experiments)
    check_holdout(m, n, len(scenario.parameters))
    folds = Folds.of_rows(m, n, seed)
    fold = folds.folds[0]
    unseen = fitter.unseen(fold)
    if unseen:
        rows = ", ".join(str(row + 1) for row in fold.rows[:12]) + (", …" if n > 12 else "")
        raise IdentifiabilityError(
            f"keeping back the {n} measurements {folds.how} (rows {rows}) leaves {m - n} that do "
            f"not see {'; '.join(unseen)}: keep back other rows (another --holdout-seed) or fewer, "
            f"or check by blocks (--holdout-by COLUMN) or folds (--folds K), which report such a "
            f"fold by name and check the others")
    result = fitter.fit(fold)
    fitted = fitter.others(fold)
    return (result, IdentifiedModel.of(result, scenario, fitter.experiments.rows(fitted)),
            fitter.held_out(result, fold))


def cross_validate(measurements: pd.DataFrame | str | Path, scenario: ScenarioOnRobot,
                   folds: Folds, allow_extra: bool = False, **options) -> CrossValidation:
    """Hold every fold out in turn: identify from the other rows, predict the fold.

    A fold whose other rows cannot identify the set, or whose fit does not converge, is kept as
    an :class:`UnfittedFold`; the fits' plausibility warnings are recorded (``warned``), not
    repeated once per fold.

    Args:
        measurements: The table or its CSV file (without a block column: :func:`read_blocks`).
        scenario: The scenario, resolved on the robot, whose parameters are identified.
        folds: The folds (:class:`Folds`).
        allow_extra: Ignore columns the measurements do not use.
        **options: Passed on to :func:`identify`.

    Raises:
        InputError, PlausibilityError: what :func:`identify` refuses in a fold's fit.
    """
    fitter = _FoldFitter(_table(measurements, scenario.robot, allow_extra), scenario, allow_extra,
                         options)
    fitted, unfitted, warned = [], [], []
    for fold in folds.folds:
        unseen = fitter.unseen(fold)
        if unseen:
            left = len(fitter.experiments) - len(fold.rows)
            unfitted.append(UnfittedFold(fold, f"the other {left} measurements cannot identify "
                                               f"the set", unseen))
            continue
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", PlausibilityWarning)
            try:
                result = fitter.fit(fold)
            except ConvergenceError as error:
                unfitted.append(UnfittedFold(fold, f"the fit did not converge ({error})"))
                continue
        plausibility = [w for w in caught if issubclass(w.category, PlausibilityWarning)]
        if plausibility:
            warned.append(fold.label)
        for other in caught:  # any other warning is the caller's to see
            if other not in plausibility:
                warnings.warn_explicit(other.message, other.category, other.filename, other.lineno)
        fitted.append(fitter.held_out(result, fold))
    return CrossValidation(folds.how, tuple(fitted), tuple(unfitted), len(fitter.experiments),
                           tuple(fold.label for fold in folds.folds), tuple(warned))
