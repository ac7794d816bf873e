"""An identified model: the nominal robot, the identified values and the frame they were found in.

What ``identify`` found and ``predict`` uses, with nothing else needed: the robot's model file, the
identified parameters (estimates, standard errors, their correlations, units, and what each
stands for when others merged into it), the parameters the minimal set dropped, the frame the
measurements were in with its nominal placement, and the arm's weight the model's joint springs
held (the gravity vector, the calibration tool's point mass, the weight compensator's law; the
links' masses are the robot file's, pinned by its hash). Its file is ``identified.csv``
(:mod:`~testbed.estimator.identified_model_file`).

Predictions, for any poses and loads:

- in the measurements' frame (``"tracker"`` for a tracker-frame model): the whole model, the
  identified placement of the base frame applied, as the tracker would read the SMR;
- in the robot's base frame (``"base"``): the robot's parameters alone, no placement. Where a
  placement component merged into a robot parameter (the base's z into d1, its turn about z into
  θ1), these positions are the robot's own up to that component: measurements in the tracker's
  frame cannot tell the base's height from d1.

Both carry the weight as the fit did (a gravity model sags unloaded too), and both come with their
uncertainty, the covariance J Σ Jᵀ of each position from the parameters' covariance Σ
(:mod:`~testbed.estimator.position_uncertainty`).
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from testbed.errors import InputError
from testbed.estimator.arm_weight import ArmWeight
from testbed.estimator.estimator_model import EstimatorModel
from testbed.estimator.measurement_frame import MeasurementFrame
from testbed.estimator.merge_relations import at_estimate, merge_relations
from testbed.estimator.model_error import ModelError
from testbed.estimator.position_uncertainty import position_covariances
from testbed.estimator.registration import Registration, registration_of
from testbed.pose_set import PoseSet
from testbed.robot.parameters import ParameterSet
from testbed.robot.robot_model import KR270_MJCF, RobotModel, model_label
from testbed.scenario.scenario_on_robot import ScenarioOnRobot
from testbed.scenario.tracker import FRAMES, xyz_rotation

COVARIANCES = ("stated", "scaled")  # as testbed.estimator.identification's

if TYPE_CHECKING:  # predicting needs no identification (nor its scipy)
    from testbed.estimator.identification import IdentificationResult


@dataclass(frozen=True, eq=False)
class IdentifiedModel:
    """An identified model, as ``identified.csv`` holds it.

    Attributes:
        robot: The nominal robot the parameters deviate from.
        scenario: The name of the scenario it was identified in (provenance).
        parameters: The identified parameters, in the order of ``estimate`` and ``std``.
        estimate: X̂, shape (p,), in the parameters' units.
        std: Standard errors, shape (p,), in the parameters' units.
        combinations: What each parameter stands for (``"d1 + base.z_mm"``; its own name when
            nothing merged into it), one per parameter.
        merged: ``(dropped, into)`` pairs: a candidate the minimal set dropped and the kept
            parameters it merged into (``("base.z_mm", "d1")``); held at nominal.
        unseen: Candidates not seen at all by the measurements; held at nominal.
        frame_name: The frame the measurements were in, ``"base"`` or ``"tracker"``.
        frame_position_mm: The frame's nominal origin in the base frame, in [mm].
        frame_rotation_deg: Its nominal axes, R = Rx Ry Rz of these angles, in [deg].
        covariance: The covariance ``std`` comes from: ``"stated"`` (the tracker's σ) or
            ``"scaled"`` (by the residuals' χ²/dof, :mod:`~testbed.estimator.identification`).
        covariance_scale: The factor the scaling put on every standard error (1 when stated).
        weight: The arm's weight the joint springs held in the fit (its tool a point mass), or
            None for a weightless model.
        weight_stated: Whether the model states its weight; a file without the weight settings
            does not, and predicts nothing (it would drop or invent the weight).
        correlation: The parameters' correlation matrix, shape (p, p), or None when not stated;
            the covariance is diag(std) · correlation · diag(std).
        model_error: The model's error at a new pose beyond the tracker's noise, τ, as a
            held-out check of the fit measured it (:mod:`~testbed.estimator.model_error`), or
            None without one.
    """

    robot: RobotModel
    scenario: str
    parameters: ParameterSet
    estimate: np.ndarray
    std: np.ndarray
    combinations: tuple[str, ...]
    merged: tuple[tuple[str, str], ...] = ()
    unseen: tuple[str, ...] = ()
    frame_name: str = "base"
    frame_position_mm: tuple[float, float, float] = (0.0, 0.0, 0.0)
    frame_rotation_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    covariance: str = "stated"
    covariance_scale: float = 1.0
    weight: ArmWeight | None = None
    weight_stated: bool = True
    correlation: np.ndarray | None = None
    model_error: ModelError | None = None

    def __post_init__(self) -> None:
        p = len(self.parameters)
        self._check_weight_and_correlation(p)
        for name in ("estimate", "std"):
            values = np.asarray(getattr(self, name), dtype=float)
            if values.shape != (p,):
                raise InputError(f"an identified model of {p} parameters needs {p} values of "
                                 f"{name}, got shape {values.shape}")
            object.__setattr__(self, name, values)
        if len(self.combinations) != p:
            raise InputError(f"an identified model of {p} parameters needs {p} combinations, "
                             f"got {len(self.combinations)}")
        if self.covariance not in COVARIANCES:
            raise InputError(f"unknown covariance {self.covariance!r}; the standard errors come "
                             f"from one of {', '.join(COVARIANCES)}")
        scale = float(self.covariance_scale)
        if not (np.isfinite(scale) and scale > 0) or (self.covariance == "stated" and scale != 1):
            raise InputError(f"the covariance scale {self.covariance_scale!r} is not a factor of "
                             f"a {self.covariance} covariance: 1 when stated, a positive "
                             f"sigma-hat/sigma when scaled")
        object.__setattr__(self, "covariance_scale", scale)
        if self.frame_name not in FRAMES:
            raise InputError(f"unknown measurement frame {self.frame_name!r}; choose one of "
                             f"{', '.join(FRAMES)}")

    def _check_weight_and_correlation(self, p: int) -> None:
        if self.weight is None and len(self.parameters.masses):
            raise InputError(f"an identified model with {', '.join(self.parameters.masses.names)} "
                             f"(the weight's sag beyond the nominal masses) carries the arm's "
                             f"weight; give it the weight it was identified with")
        if self.weight is not None and (self.weight.gravity.tool is None or not self.weight_stated):
            raise InputError("an identified model's weight carries the calibration tool as a "
                             "point mass (ArmWeight.of a scenario's [model]) and is stated")
        if self.correlation is None:
            return
        correlation = np.array(self.correlation, dtype=float)
        if correlation.shape != (p, p) or not np.allclose(correlation, correlation.T, rtol=0,
                                                          atol=0):
            raise InputError(f"an identified model of {p} parameters needs a symmetric {p} x {p} "
                             f"correlation matrix, got shape {correlation.shape}")
        correlation.flags.writeable = False
        object.__setattr__(self, "correlation", correlation)

    @property
    def covariance_matrix(self) -> np.ndarray:
        """Σ = diag(std) · correlation · diag(std), shape (p, p), in the parameters' units.

        Raises:
            InputError: the model states no correlations (its file was written without them).
        """
        if self.correlation is None:
            raise InputError(f"the identified model of scenario '{self.scenario}' states the "
                             f"standard errors but not the correlations of its parameters; "
                             f"identify again to record them")
        return self.std[:, None] * self.correlation * self.std[None, :]

    @classmethod
    def of(cls, result: IdentificationResult, scenario: ScenarioOnRobot,
           experiments: PoseSet | None = None) -> IdentifiedModel:
        """The model an identification in ``scenario`` (resolved on its robot) found.

        With the ``experiments`` of the measurements (their rows in order; the outliers the fit
        dropped are left out here), the combinations of the parameters others merged into say
        what they stand for at the estimate too (:meth:`with_merges_at`).
        """
        reduced, robot = scenario.reduction, scenario.robot
        merged, unseen, stands_for = (), (), {}
        if reduced is not None:
            merged, unseen, stands_for = reduced.merged, reduced.unseen, reduced.combinations
        tracker = scenario.tracker
        placement = ((tuple(tracker.position_mm), tuple(np.rad2deg(tracker.rotation_rad).tolist()))
                     if tracker.in_tracker_frame else ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)))
        model = cls(robot, scenario.name, result.parameters, result.estimate, result.std,
                    tuple(stands_for.get(name, name) for name in result.parameters.names),
                    merged, unseen, tracker.frame, *placement, result.covariance_basis,
                    result.covariance_scale, weight=ArmWeight.of(scenario.model, robot),
                    correlation=_correlation_of(result.covariance))
        if experiments is None:
            return model
        rows = np.setdiff1d(np.arange(len(experiments)),
                            [outlier.row - 1 for outlier in result.dropped])
        return model.with_merges_at(experiments.rows(rows))

    def with_merges_at(self, experiments: PoseSet) -> IdentifiedModel:
        """This model with each combination saying, after its first-order label, what the
        parameter stands for at the estimate over ``experiments`` (the fit's poses), where a
        merged parameter enters it there (:mod:`~testbed.estimator.merge_relations`)."""
        if not self.merged:
            return self
        relations = merge_relations(self.model, self.estimate,
                                    tuple(name for name, _ in self.merged), experiments)
        unit = self.parameters.space.spec
        listed = {name: tuple(into.split(" and ")) for name, into in self.merged}
        return dataclasses.replace(self, combinations=tuple(
            at_estimate(name, label, relations, listed, lambda n: unit(n).unit)
            for name, label in zip(self.parameters.names, self.combinations, strict=True)))

    def to_frame(self) -> pd.DataFrame:
        """One row per parameter: ``parameter, estimate, std, unit, combination``."""
        return pd.DataFrame({"parameter": self.parameters.names, "estimate": self.estimate,
                             "std": self.std, "unit": self.parameters.units,
                             "combination": self.combinations})

    @property
    def robot_label(self) -> str:
        """The robot as the file names it: ``""`` for the KR 270, ``assets/…`` for a robot shipped
        with the testbed, else the model file's absolute path (:func:`model_label`)."""
        path = self.robot.mjcf_path
        return "" if path.resolve() == KR270_MJCF.resolve() else model_label(path)

    @property
    def frame(self) -> MeasurementFrame:
        """The measurements' frame at its nominal placement."""
        if self.frame_name == "base":
            return MeasurementFrame.base()
        return MeasurementFrame("tracker", xyz_rotation(np.deg2rad(self.frame_rotation_deg)),
                                np.asarray(self.frame_position_mm, dtype=float))

    @functools.cached_property
    def model(self) -> EstimatorModel:
        """The estimator's model of these parameters, in the measurements' frame."""
        return EstimatorModel.nominal(self.parameters, self.robot, frame=self.frame,
                                      weight=self.weight)

    @functools.cached_property
    def _robot_part(self) -> tuple[EstimatorModel, np.ndarray]:
        """The model of the robot's parameters alone, in its base frame (the weight is in it),
        and which of the parameters they are, a mask of shape (p,)."""
        keep = ~self.parameters.mask("frame")
        robot_params = ParameterSet(tuple(s for s, k in zip(self.parameters.specs, keep,
                                                            strict=True) if k),
                                    self.parameters.space)
        return EstimatorModel.nominal(robot_params, self.robot, weight=self.weight), keep

    @property
    def registration(self) -> Registration | None:
        """The base frame in the tracker frame found (None in the base frame)."""
        if self.frame_name == "base":
            return None
        return registration_of(self.frame, self.parameters, self.estimate)

    def predict_mm(self, experiments: PoseSet, frame: str | None = None) -> np.ndarray:
        """The SMR's positions at the experiments (deflected under their loads and, for a gravity
        model, under the arm's weight), shape (m, 3), [mm].

        Args:
            experiments: Poses and loads.
            frame: ``"base"`` (the robot's base frame, no placement applied) or the model's
                measurement frame (``"tracker"``: the identified placement applied); default the
                measurement frame.

        Raises:
            InputError: ``"tracker"`` for a model identified in the base frame, or another name;
                a model that does not state its weight.
        """
        model, keep = self._model_in(frame)
        return model.predict_mm(self.estimate[keep], experiments.q_rad, experiments.wrench,
                                experiments.target)

    def predict_with_covariance(self, experiments: PoseSet, frame: str | None = None,
                                model_error: bool = True):
        """The positions of :meth:`predict_mm` and their covariances J Σ Jᵀ (+ τ² I), shapes
        (m, 3) [mm] and (m, 3, 3) [mm²], J = dp/dX at the estimate (the exact Jacobian, springs
        and weight in it) and Σ the covariance of the parameters the frame uses (the robot's
        alone in the base frame: the registration's share of the uncertainty is the tracker
        frame's); with ``model_error`` and a :attr:`model_error`, plus its τ² I, the model's
        own error at a new pose (isotropic: the same in either frame), so that the covariance is
        that of the prediction about the true position, not of the estimate alone.

        Raises:
            InputError: as :meth:`predict_mm`, and a model that states no correlations.
        """
        model, keep = self._model_in(frame)
        covariance = self.covariance_matrix[np.ix_(keep, keep)]
        positions, jacobian = model.predict_with_jacobian(self.estimate[keep], experiments.q_rad,
                                                          experiments.wrench, experiments.target)
        covariances = position_covariances(jacobian, covariance)
        if model_error and self.model_error is not None:
            covariances = covariances + self.model_error.covariance_mm2()
        return positions, covariances

    def model_in(self, frame: str | None = None) -> tuple[EstimatorModel, np.ndarray]:
        """The estimator's model that predicts in ``frame`` and the mask of the parameters it
        uses, shape (p,): what :meth:`predict_mm` evaluates, for a caller that needs more of it
        (the joint Jacobian of :mod:`~testbed.estimator.compensation`).

        Raises:
            InputError: as :meth:`predict_mm`.
        """
        return self._model_in(frame)

    def _model_in(self, frame: str | None) -> tuple[EstimatorModel, np.ndarray]:
        """The model that predicts in ``frame`` (default the measurements') and the mask of the
        parameters it uses, shape (p,); refuses what cannot be predicted."""
        frame = self.frame_name if frame is None else frame
        if frame not in FRAMES:
            raise InputError(f"unknown frame {frame!r}; choose one of {', '.join(FRAMES)}")
        if frame == "tracker" and self.frame_name == "base":
            raise InputError(
                f"the model was identified from base-frame measurements (scenario "
                f"'{self.scenario}'): it has no tracker frame to predict in; predict in the base "
                f"frame, or identify from tracker-frame measurements"
            )
        if not self.weight_stated:
            raise InputError(
                f"the identified model of scenario '{self.scenario}' does not state whether its "
                f"joint springs held the arm's weight (gravity, tool mass, compensator), so its "
                f"predictions would drop or invent the weight: identify again (python -m "
                f"testbed identify) to write an identified.csv that records it"
            )
        if frame == "base":
            return self._robot_part
        return self.model, np.ones(len(self.parameters), dtype=bool)


def _correlation_of(covariance: np.ndarray) -> np.ndarray:
    """The correlation matrix of a covariance, shape (p, p); a parameter of zero variance is
    uncorrelated (its row and column 0, its diagonal 1)."""
    covariance = np.asarray(covariance, dtype=float)
    std = np.sqrt(np.clip(np.diagonal(covariance), 0.0, None))
    scale = np.outer(std, std)
    correlation = np.divide(covariance, scale, out=np.zeros_like(covariance), where=scale > 0)
    correlation = np.clip((correlation + correlation.T) / 2, -1.0, 1.0)
    np.fill_diagonal(correlation, 1.0)
    return correlation
