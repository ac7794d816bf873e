"""The simulated truth: the geometry and joint compliances of one physical robot.

A campaign draws its robot once (docs/scenarios.md, "Truth"): the deviating geometric parameters from
independent normal distributions (standard deviations of :class:`~testbed.scenario.TruthSpec`:
lengths ``length_std_mm``, angles ``offset_std_rad``), the others exactly nominal, and the joint
compliances of the scenario or of the robot file. The truth is written to a small JSON file so that
a campaign can be reproduced and audited; for the KR 270::

    {"format": "testbed-truth-1",
     "deviation": {"d1_mm": ..., ..., "d6_mm": ..., "theta1_rad": ..., ..., "theta6_rad": ...},
     "compliances_rad_per_Nm": {"k1": ..., ..., "k6": ...},
     "gravity": false,
     "metadata": {...},
     "tracker": {"position_mm": [...], "rotation": [[...], [...], [...]]}}

``tracker``, where the cell's tracker really stands, is present only when the truth misplaced it
(docs/cell.md: the registration error); the SMR's true centre is in the deviation
(``smr.x_mm`` …). Two errors the estimator's model lacks are present only when the scenario asks
for them (``[truth] mass_scale``, ``transmission_error_arcsec``): ``mass_scale``, the factor on
the weight of the links and the tool, and ``transmission_error``, the gears' periodic angle errors
(:mod:`testbed.truth.transmission_error`).

The deviation lists the parameters the model file names (or all of ``geometric`` for a file that
names none: ``"j2.x_mm"``, ``"j2.rot_y_rad"``, ``"j2.offset_rad"``, ``"smr.x_mm"`` …), and any
other that deviates; a name the file aliases is written as the alias with its unit (``a2_mm``).
Compliances are keyed by joint, by the file's names (``k1``) or the generic ones (``j1.k``); both
are read. Floats are written with full precision (``repr``), so reading a file back gives the same
robot bit for bit. Nothing in the estimator may read these numbers; they exist to simulate and to
validate.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from testbed.atomic import write_json
from testbed.errors import InputError, ParameterError, did_you_mean
from testbed.robot.parameters import Deviation, ParameterSpace, ParameterSpec
from testbed.robot.robot_model import RobotModel
from testbed.scenario import TruthSpec
from testbed.scenario.tracker import TrackerSpec
from testbed.truth.laser_tracker import TrackerPlacement
from testbed.truth.statics import check_compliances
from testbed.truth.transmission_error import ARCSEC_RAD, TransmissionError

FORMAT = "testbed-truth-1"
_KEYS = ("format", "deviation", "compliances_rad_per_Nm", "gravity", "metadata", "tracker",
         "mass_scale", "transmission_error")


@dataclass(frozen=True, eq=False)
class TrueRobot:
    """One physical robot: how it differs from the nominal model.

    Attributes:
        deviation: Geometric deviation of the robot's named geometry (the KR 270's
            ``geometric12``; ``ParameterSpace.named_geometry``) and of any other parameter that
            deviates, each in its unit (zero for the listed parameters that do not deviate).
        compliances_rad_per_Nm: Shape (n,), joint compliances, in [rad/(N*m)] ([m/N] for a slide);
            0 is rigid.
        gravity: Whether the links weigh. Off in the seed (external loads only); on, the truth sags
            under its own (estimated) masses, an effect the estimator's model does not contain.
        metadata: Free-form provenance (scenario, seed), written to and read from the JSON file.
        tracker: Where the cell's tracker really stands (None: at its nominal placement). Not the
            robot, but drawn with it: the registration error is part of the simulated truth.
        mass_scale: The factor on the weight of its links and tool, > 0 (1: the stated masses;
            a truth with gravity only).
        transmission_error: Its gears' periodic angle errors (None: none).
    """

    deviation: Deviation
    compliances_rad_per_Nm: np.ndarray
    gravity: bool = False
    metadata: dict = field(default_factory=dict, compare=False)
    tracker: TrackerPlacement | None = None
    mass_scale: float = 1.0
    transmission_error: TransmissionError | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.deviation, Deviation) or self.deviation.values.ndim != 1:
            raise ParameterError("a true robot's deviation is one Deviation vector")
        if self.deviation.has("compliance"):
            raise ParameterError(
                "a true robot's compliances go in compliances_rad_per_Nm, not in its deviation"
            )
        if self.deviation.has("frame"):
            raise ParameterError(
                "a true robot's deviation holds no base-frame placement (base.*): where the "
                "tracker really stands is the true tracker's placement (testbed.truth.laser_tracker)"
            )
        space = self.deviation.parameters.space
        given = self.deviation.as_dict()
        params = _truth_parameters(space, [name for name, value in given.items() if value != 0.0])
        values = params.values(given)
        if not np.all(np.isfinite(values)):
            raise ParameterError("a true robot's geometric deviation contains NaN or inf")
        object.__setattr__(self, "deviation", Deviation(params, values))
        object.__setattr__(self, "compliances_rad_per_Nm",
                           check_compliances(self.compliances_rad_per_Nm, space.n_joints))
        object.__setattr__(self, "gravity", bool(self.gravity))
        if isinstance(self.mass_scale, bool) or not (np.isfinite(self.mass_scale)
                                                     and self.mass_scale > 0):
            raise ParameterError(f"a true robot's mass_scale is a factor > 0 on its masses, got "
                                 f"{self.mass_scale!r}")
        if self.mass_scale != 1.0 and not self.gravity:
            raise ParameterError(f"a true robot without gravity weighs nothing: its mass_scale "
                                 f"{self.mass_scale!r} needs gravity = true")
        object.__setattr__(self, "mass_scale", float(self.mass_scale))
        error = self.transmission_error
        if error is not None and error.n_joints != space.n_joints:
            raise ParameterError(f"a true robot's transmission error covers {error.n_joints} "
                                 f"joints; the robot has {space.n_joints}")

    @classmethod
    def nominal(cls, robot: RobotModel, compliances_rad_per_Nm=None,
                gravity: bool = False) -> TrueRobot:
        """``robot``'s nominal geometry with the given compliances (None: the robot file's)."""
        if compliances_rad_per_Nm is None:
            compliances_rad_per_Nm = robot.compliance_rad_per_Nm
        return cls(Deviation.zero(robot.parameters.named_geometry, robot.parameters),
                   compliances_rad_per_Nm, gravity)

    @classmethod
    def draw(cls, rng: np.random.Generator, truth_spec: TruthSpec,
             robot: RobotModel, tracker: TrackerSpec | None = None) -> TrueRobot:
        """Draw a robot as a scenario's ``truth`` describes it.

        Args:
            rng: The campaign's truth stream (the tracker noise comes from another one).
            truth_spec: Which parameters deviate and by how much, the compliances, gravity, and
                the errors of the SMR's centre and of the tracker's registration.
            robot: The robot description; its compliances are taken when the spec gives none.
            tracker: The scenario's tracker (its nominal placement), needed when the truth
                misplaces it.

        The deviating parameters are drawn first, then the SMR's error, then the tracker's
        placement, then the gears' transmission errors, each only when asked for, so the
        deviations a seed draws do not depend on whether the later ones are drawn too.
        The spec checked itself when it was built (:class:`~testbed.scenario.TruthSpec`).
        """
        drawn: dict[str, float] = {}
        if truth_spec.deviating.strip():
            deviating = robot.parameter_set(truth_spec.deviating)
            if deviating.mask("compliance").any():
                raise ParameterError(
                    f"truth.deviating lists compliances {deviating.compliances.names}; the true "
                    f"compliances are set by truth.compliances_rad_per_Nm instead"
                )
            lengths = np.array([unit == "mm" for unit in deviating.units])
            std = np.where(lengths, truth_spec.length_std_mm, truth_spec.offset_std_rad)
            drawn = dict(zip(deviating.names, std * rng.standard_normal(len(deviating)), strict=True))
        if truth_spec.smr_std_mm > 0:  # every target's centre, ``smr`` first
            targets = robot.parameters.named_sets["smr"]
            for name, error in zip(targets, truth_spec.smr_std_mm
                                   * rng.standard_normal(len(targets)), strict=True):
                drawn[name] = drawn.get(name, 0.0) + float(error)
        placement = None
        if truth_spec.misplaces_tracker:
            if tracker is None:
                raise InputError("the truth misplaces the tracker: give the scenario's tracker "
                                 "(its nominal placement) to TrueRobot.draw")
            placement = TrackerPlacement.draw(rng, tracker, truth_spec)
        transmission = None
        if truth_spec.transmission_error_arcsec > 0:
            transmission = TransmissionError.draw(
                rng, robot.n_joints, truth_spec.transmission_error_arcsec * ARCSEC_RAD)
        params = _truth_parameters(robot.parameters, list(drawn))
        compliances = truth_spec.compliances_rad_per_Nm
        if compliances is None:
            compliances = robot.compliance_rad_per_Nm
        return cls(Deviation(params, params.values(drawn)), np.asarray(compliances, dtype=float),
                   truth_spec.gravity, tracker=placement, mass_scale=truth_spec.mass_scale,
                   transmission_error=transmission)

    def to_dict(self) -> dict:
        deviation = {_file_key(spec): float(value)
                     for spec, value in zip(self.deviation.parameters.specs, self.deviation.values,
                                            strict=True)}
        compliances = {spec.name: float(self.compliances_rad_per_Nm[spec.index])
                       for spec in _compliance_specs(self.deviation.parameters.space)}
        return {
            "format": FORMAT,
            "deviation": deviation,
            "compliances_rad_per_Nm": compliances,
            "gravity": self.gravity,
            "metadata": dict(self.metadata),
        } | ({} if self.tracker is None else {"tracker": self.tracker.to_dict()}) | (
            {} if self.mass_scale == 1.0 else {"mass_scale": self.mass_scale}) | (
            {} if self.transmission_error is None
            else {"transmission_error": self.transmission_error.to_dict()})

    @classmethod
    def from_dict(cls, data: dict, robot: RobotModel, source: str = "truth"):
        """Read a robot from :meth:`to_dict`'s layout; raises InputError naming what is wrong.

        Args:
            data: The parsed JSON object.
            robot: The robot the file describes.
            source: Where it came from, for messages.
        """
        if not isinstance(data, dict):
            raise InputError(f"{source}: expected a JSON object, got {type(data).__name__}")
        if data.get("format") != FORMAT:
            raise InputError(
                f"{source}: 'format' is {data.get('format')!r}, expected '{FORMAT}'; is this a "
                f"truth file written by the testbed?"
            )
        unknown = sorted(set(data) - set(_KEYS))
        if unknown:
            described = ", ".join(name + did_you_mean(name, _KEYS) for name in unknown)
            raise InputError(f"{source}: unknown key(s) {described}; a truth file has the keys "
                             f"{', '.join(_KEYS)}")
        space = robot.parameters
        geometric = [spec for spec in space.specs if spec.kind in ("length", "rotation", "offset")]
        listed = [space.spec(name) for name in space.named_geometry]
        deviation = _numbers(data, "deviation", listed, geometric, source)
        compliances = _numbers(data, "compliances_rad_per_Nm", _compliance_specs(space),
                               _compliance_specs(space), source)
        gravity = data.get("gravity", False)
        if not isinstance(gravity, bool):
            raise InputError(f"{source}: 'gravity' must be true or false, got {gravity!r}")
        metadata = data.get("metadata", {})
        if not isinstance(metadata, dict):
            raise InputError(f"{source}: 'metadata' must be an object, got {metadata!r}")
        tracker = None
        if "tracker" in data:
            tracker = TrackerPlacement.from_dict(data["tracker"], source)
        mass_scale = data.get("mass_scale", 1.0)
        if isinstance(mass_scale, bool) or not isinstance(mass_scale, int | float):
            raise InputError(f"{source}: 'mass_scale' must be a number > 0, got {mass_scale!r}")
        transmission = None
        if "transmission_error" in data:
            transmission = TransmissionError.from_dict(data["transmission_error"],
                                                       space.n_joints, source)
        try:
            return cls(Deviation.from_dict(deviation, space),
                       np.array([compliances[s.name] for s in _compliance_specs(space)]),
                       gravity, metadata, tracker, float(mass_scale), transmission)
        except (ParameterError, InputError) as exc:
            raise InputError(f"{source}: {exc}") from None

    def write_json(self, path: str | Path) -> None:
        """Write the robot to a JSON file atomically (never half-written)."""
        write_json(path, self.to_dict())

    @classmethod
    def read_json(cls, path: str | Path, robot: RobotModel) -> TrueRobot:
        """Read a truth file strictly: no unknown, missing or repeated key, finite numbers.

        Args:
            path: The file.
            robot: The robot it describes.

        Raises:
            InputError: naming the file and what is wrong (a repeated key too, which plain JSON
                readers resolve silently by keeping the last).
        """
        path = Path(path)
        if not path.is_file():
            raise InputError(f"truth file {path} does not exist")
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError as exc:
            raise InputError(f"{path} is not a UTF-8 JSON file: {exc}") from None
        if not text.strip():
            raise InputError(f"{path} is empty; a truth file is the JSON object that "
                             f"'measure --truth-out' writes")
        try:
            data = json.loads(text, object_pairs_hook=functools.partial(_unique_keys, path))
        except json.JSONDecodeError as exc:
            raise InputError(f"{path} is not a valid JSON file: {exc}") from None
        return cls.from_dict(data, robot, source=str(path))


def _truth_parameters(space: ParameterSpace, deviating: list[str]):
    """The named geometry and the deviating parameters, in the space's order."""
    named = space.named_geometry
    return space.parameter_set([*named, *(n for n in deviating if n not in named)])


def _compliance_specs(space: ParameterSpace) -> list[ParameterSpec]:
    return sorted((spec for spec in space.specs if spec.kind == "compliance"),
                  key=lambda spec: spec.index)


def _file_key(spec: ParameterSpec) -> str:
    """A parameter's key in the file: a generic name (it carries its unit), or an alias and unit."""
    if spec.name == spec.generic or spec.kind == "compliance":
        return spec.name
    return f"{spec.name}_{spec.unit}"


def _unique_keys(path: Path, pairs: list[tuple[str, object]]) -> dict:
    keys = [key for key, _ in pairs]
    repeated = sorted({key for key in keys if keys.count(key) > 1})
    if repeated:
        raise InputError(f"{path}: key(s) {', '.join(map(repr, repeated))} appear more than once "
                         f"in one object; give each once (a JSON reader would keep the last)")
    return dict(pairs)


def _numbers(data: dict, key: str, required: list[ParameterSpec], allowed: list[ParameterSpec],
             source: str) -> dict[str, float]:
    """The numbers of one block, by parameter name: every required key, and any allowed one."""
    block = data.get(key)
    names = [_file_key(spec) for spec in required]
    if not isinstance(block, dict):
        raise InputError(f"{source}: '{key}' must be an object with keys {', '.join(names)}")
    accepted = {_file_key(spec): spec.name for spec in allowed} | {
        spec.generic: spec.name for spec in allowed}
    missing = [k for k, spec in zip(names, required, strict=True)
               if k not in block and spec.generic not in block]
    extra = sorted(set(block) - set(accepted))
    if missing or extra:
        raise InputError(
            f"{source}: '{key}' needs the keys {', '.join(names)}"
            + (f"; missing {', '.join(missing)}" if missing else "")
            + (f"; unknown {', '.join(n + did_you_mean(n, names) for n in extra)}" if extra else "")
        )
    out: dict[str, float] = {}
    for file_key, value in block.items():
        if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
            raise InputError(f"{source}: {key}.{file_key} = {value!r} is not a finite number")
        if accepted[file_key] in out:
            raise InputError(f"{source}: '{key}' gives {accepted[file_key]} twice")
        out[accepted[file_key]] = float(value)
    return out
