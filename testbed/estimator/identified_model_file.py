"""``identified.csv``: an identified model in one strict CSV table, all ``predict`` needs.

Six columns, in this order: ``kind,name,value,std,unit,combination``. Every row is one of:

==============  =================================================================================
kind            the row
==============  =================================================================================
setting         one fact about the model; ``name`` one of :data:`SETTINGS`, each exactly once:
                ``format`` (``testbed-identified-1``), ``scenario`` (its name), ``robot`` (``''``
                for the KR 270, ``assets/…`` for a robot shipped with the testbed, else the model
                file's absolute path), ``robot_sha256`` (of that file: a changed file is refused),
                ``frame`` (``base`` or ``tracker``: the measurements' frame) and its nominal
                placement in the base frame, ``frame.x_mm`` … ``frame.rot_z_deg`` (R = Rx Ry Rz,
                as ``[tracker] rotation_deg``; zeros for the base frame); and, optional (a file
                without them reads as the stated σ), ``covariance`` (``stated``: the std come
                from the tracker's σ; ``scaled``: from σ̂, the residuals' χ²/dof) and
                ``covariance_scale`` (the factor on every std, σ̂/σ; 1 when stated); and,
                optional, the model error at a new pose a held-out check measured
                (:mod:`~testbed.estimator.model_error`): ``model_error_mm`` (τ per
                coordinate, unit ``mm``) with ``model_error_source`` (the check, in words),
                both or neither
parameter       an identified parameter: ``value`` its estimate, ``std`` its standard error,
                ``unit`` its unit, ``combination`` what it stands for (``d1 + base.z_mm`` when
                the base's z merged into d1, first order; then, where a merged parameter
                enters it at the estimate, what it stands for there,
                :mod:`~testbed.estimator.merge_relations`; its own name when nothing did)
merged          a candidate the minimal set dropped: ``combination`` the parameters it merged
                into (``d1``; several joined by `` and ``); held at nominal
unseen          a candidate no measurement sees; held at nominal
registration    tracker frame only: the base frame in the tracker frame found
                (:mod:`~testbed.estimator.registration`), the six numbers ``x_mm … rot_z_deg``
                and the transform's entries ``T11 … T44``; they follow from the parameter rows,
                and a file where they do not (an edited estimate) is refused
correlation     the correlation of two identified parameters, ``name`` the pair ``a1~d1``,
                ``value`` in [-1, 1]; every pair once, or none (a file without them gives no
                predicted uncertainty). The covariance is diag(std) · correlation · diag(std):
                a scaling of the standard errors leaves the correlations as they are
==============  =================================================================================

The model's weight, settings of their own (:data:`_WEIGHT_SETTINGS`): ``gravity`` (``on`` or
``off``: whether the joint springs held the arm's weight in the fit). With ``on``, everything the
estimator's weight was built from, as it was (:mod:`~testbed.estimator.arm_weight`): the gravity
vector ``gravity.x_m_per_s2 … gravity.z_m_per_s2`` (base frame), the calibration tool's point
mass ``tool.mass_kg`` at ``tool.x_mm … tool.z_mm`` (tool frame), and ``compensator`` (``on`` or
``off``) with, when on, its law ``compensator.joint`` (the joint's name), ``compensator.reference_rad``,
``compensator.torque_Nm``, ``compensator.rate_Nm_per_rad`` and ``compensator.share``
(:class:`~testbed.robot.compensator.WeightCompensator`); the links' masses are the robot file's,
which ``robot_sha256`` pins. A file without any of them is read (its parameters are as good as
they were), but states no weight, and :meth:`IdentifiedModel.predict_mm` refuses to predict
from it.

Cells a row does not use are empty (``std`` outside parameter rows, ``value`` of merged and unseen
rows, ``combination`` outside parameter and merged rows); ``unit`` is the number's, or empty.
Numbers are written with full precision (``repr``): a file read back gives the same model bit for
bit, and writing it again gives the same bytes.

:func:`read_identified_model` refuses anything else, naming the file, the row (numbered from 1
after the header) and the fix: another table (a campaign's ``parameter, estimate, std, unit`` too),
an unknown column, kind, setting or parameter, a missing or repeated setting, parameter or
registration entry, a cell the row does not use filled, a unit other than the number's, a number
that is not finite, a negative standard error, a base-frame placement that is not zero, a robot
file that is missing, unusable or changed since, and registration rows that do not follow from the
parameter rows.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
from pathlib import Path

import numpy as np

from testbed.atomic import atomic_path
from testbed.errors import InputError, ModelFileError, did_you_mean
from testbed.estimator.arm_weight import ArmWeight
from testbed.estimator.gravity import GravityModel
from testbed.estimator.identified_model import COVARIANCES, FRAMES, IdentifiedModel
from testbed.estimator.model_error import ModelError
from testbed.estimator.registration import SIX
from testbed.robot.compensator import WeightCompensator
from testbed.robot.robot_model import ASSETS_DIR, RobotModel, load_robot
from testbed.robot.tool_mass import ToolMass
from testbed.table_io import describe_bad_cell, read_table

FORMAT = "testbed-identified-1"
_COLUMNS = ("kind", "name", "value", "std", "unit", "combination")
KINDS = ("setting", "parameter", "merged", "unseen", "registration", "correlation")
_PLACEMENT = ("frame.x_mm", "frame.y_mm", "frame.z_mm", "frame.rot_x_deg", "frame.rot_y_deg",
             "frame.rot_z_deg")
_COVARIANCE_SETTINGS = ("covariance", "covariance_scale")  # optional: absent reads as stated, 1
_MODEL_ERROR_SETTINGS = ("model_error_mm", "model_error_source")  # optional: both or neither
SETTINGS = ("format", "scenario", "robot", "robot_sha256", "frame") + _PLACEMENT
_TRANSFORM = tuple(f"T{row}{column}" for row in range(1, 5) for column in range(1, 5))
_REGISTRATION = SIX + _TRANSFORM
# the model's weight: name -> unit (docs above); "gravity" and "compensator" are on/off
_GRAVITY = ("gravity.x_m_per_s2", "gravity.y_m_per_s2", "gravity.z_m_per_s2")
_TOOL = ("tool.mass_kg", "tool.x_mm", "tool.y_mm", "tool.z_mm")
_COMPENSATOR = ("compensator.joint", "compensator.reference_rad", "compensator.torque_Nm",
               "compensator.rate_Nm_per_rad", "compensator.share")
_WEIGHT_UNITS = {"gravity": "", **dict.fromkeys(_GRAVITY, "m/s^2"), "tool.mass_kg": "kg",
                **dict.fromkeys(_TOOL[1:], "mm"), "compensator": "", "compensator.joint": "",
                "compensator.reference_rad": "rad", "compensator.torque_Nm": "N*m",
                "compensator.rate_Nm_per_rad": "N*m/rad", "compensator.share": ""}
_WEIGHT_SETTINGS = tuple(_WEIGHT_UNITS)
_SWITCH = ("on", "off")
_PAIR = "~"  # joins the two parameters of a correlation row
_CORRELATION_TOLERANCE = 1e-9  # the least eigenvalue a correlation matrix may have below 0
_CAMPAIGN_COLUMNS = ("parameter", "estimate", "std", "unit")  # a campaign's identified.csv
_REGISTRATION_TOLERANCE = 1e-9  # |written − recomputed| of a registration entry, [mm], [deg], [1]


def write_identified_model(path: str | Path, model: IdentifiedModel) -> None:
    """Write ``identified.csv`` atomically (never half-written)."""
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8", newline="") as file:
        writer = csv.writer(file, lineterminator="\n")
        writer.writerow(_COLUMNS)
        writer.writerows(_identified_rows(model))


def _identified_rows(model: IdentifiedModel) -> list[tuple[str, ...]]:
    """The table's rows after the header, as text, in the order of the module's table."""
    placement = (*model.frame_position_mm, *model.frame_rotation_deg)
    settings = {"format": FORMAT, "scenario": model.scenario, "robot": model.robot_label,
                "robot_sha256": robot_sha256(model.robot.mjcf_path), "frame": model.frame_name}
    rows = [("setting", name, value, "", "", "") for name, value in settings.items()]
    rows += [("setting", name, _number(value), "", unit_of(name), "")
             for name, value in zip(_PLACEMENT, placement, strict=True)]
    rows += [("setting", "covariance", model.covariance, "", "", ""),
             ("setting", "covariance_scale", _number(model.covariance_scale), "", "", "")]
    if model.model_error is not None:
        rows += [("setting", "model_error_mm", _number(model.model_error.std_mm), "", "mm", ""),
                 ("setting", "model_error_source", model.model_error.source, "", "", "")]
    rows += [("parameter", name, _number(value), _number(std), unit, combination)
             for name, value, std, unit, combination in zip(
                 model.parameters.names, model.estimate, model.std, model.parameters.units,
                 model.combinations, strict=True)]
    space = model.parameters.space
    rows += [("merged", name, "", "", space.spec(name).unit, into) for name, into in model.merged]
    rows += [("unseen", name, "", "", space.spec(name).unit, "") for name in model.unseen]
    rows += _weight_rows(model) + _correlation_rows(model)
    registration = model.registration
    if registration is not None:
        values = [*registration.six.values(), *registration.transform.ravel()]
        rows += [("registration", name, _number(value), "", unit_of(name), "")
                 for name, value in zip(_REGISTRATION, values, strict=True)]
    return rows


def _weight_rows(model: IdentifiedModel) -> list[tuple[str, ...]]:
    """The setting rows of the model's weight (the module's :data:`_WEIGHT_SETTINGS`)."""
    weight = model.weight
    if weight is None:
        return [("setting", "gravity", "off", "", "", "")]
    tool, law = weight.gravity.tool, weight.compensator
    values = {"gravity": "on", **dict(zip(_GRAVITY, map(_number, weight.gravity.gravity_m_per_s2),
                                          strict=True)),
              "tool.mass_kg": _number(tool.mass_kg),
              **dict(zip(_TOOL[1:], map(_number, tool.position_mm), strict=True)),
              "compensator": "off" if law is None else "on"}
    if law is not None:
        values.update(zip(_COMPENSATOR, (
            model.robot.joint_names[law.joint], _number(law.reference_rad),
            _number(law.torque_at_reference_Nm), _number(law.rate_Nm_per_rad),
            _number(law.share)), strict=True))
    return [("setting", name, value, "", _WEIGHT_UNITS[name], "") for name, value in values.items()]


def _correlation_rows(model: IdentifiedModel) -> list[tuple[str, ...]]:
    """One row per pair of parameters (``a1~d1``, in the parameters' order), none without."""
    if model.correlation is None:
        return []
    names = model.parameters.names
    return [("correlation", f"{names[i]}{_PAIR}{names[j]}", _number(model.correlation[i, j]),
             "", "", "") for i in range(len(names)) for j in range(i + 1, len(names))]


def unit_of(name: str) -> str:
    """The unit of a setting or registration entry: ``mm``, ``deg``, a weight's or ``""``."""
    if name in _WEIGHT_UNITS:
        return _WEIGHT_UNITS[name]
    if name == "model_error_mm":
        return "mm"
    if name in _TRANSFORM:
        return "mm" if name[2] == "4" and name[1] != "4" else ""
    return name.rsplit("_", 1)[1] if name in _PLACEMENT + SIX else ""


def robot_sha256(path: Path) -> str:
    """The SHA-256 of a robot's model file, hexadecimal."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _number(value) -> str:
    return repr(float(value))


def read_identified_model(path: str | Path) -> IdentifiedModel:
    """Read ``identified.csv`` and load the robot it names.

    Raises:
        InputError: naming the file, the row and what is wrong (see the module).
    """
    path = Path(path)
    _refuse_other_tables(path)
    table = read_table(path, "identified-model", _COLUMNS,
                       fix="it is not a file python -m testbed identify wrote: pass the "
                           "identified.csv that identify (or a campaign) wrote")
    missing = [c for c in _COLUMNS if c not in table.columns]
    if missing or tuple(table.columns) != _COLUMNS:
        raise InputError(f"{path}: the columns are {', '.join(map(str, table.columns))}; an "
                         f"identified model has the columns {', '.join(_COLUMNS)}, in that order")
    rows = [(number, *map(str, cells)) for number, cells in
            enumerate(table[list(_COLUMNS)].itertuples(index=False, name=None), start=1)]
    kinds = {kind: [row for row in rows if row[1] == kind] for kind in KINDS}
    for number, kind, *_ in rows:
        if kind not in KINDS:
            raise InputError(f"{path}: row {number}: unknown kind {kind!r}"
                             f"{did_you_mean(kind, KINDS)}; the kinds are {', '.join(KINDS)}")
    settings = _settings(kinds["setting"], path)
    robot = _robot(settings, path)
    parameters, estimate, std, combinations = _parameters(kinds["parameter"], robot, path)
    merged = _dropped(kinds["merged"], robot, parameters, path, "merged")
    unseen = _dropped(kinds["unseen"], robot, parameters, path, "unseen")
    placement = [_float(settings[name], name, path) for name in _PLACEMENT]
    if settings["frame"][0] == "base" and any(placement):
        raise InputError(f"{path}: frame is 'base' but its placement {_PLACEMENT[0]} … "
                         f"{_PLACEMENT[-1]} is not zero; the base frame is the robot's own: write "
                         f"zeros, or frame = 'tracker' for a tracker's nominal placement")
    covariance, scale = _covariance(settings, path)
    weight, stated = _weight(settings, robot, path)
    model = IdentifiedModel(robot, settings["scenario"][0], parameters, estimate, std,
                            combinations, tuple(merged), tuple(name for name, _ in unseen),
                            settings["frame"][0], tuple(placement[:3]), tuple(placement[3:]),
                            covariance, scale, weight=weight, weight_stated=stated,
                            correlation=_correlation(kinds["correlation"], parameters, path),
                            model_error=_model_error(settings, path))
    _check_registration(kinds["registration"], model, path)
    return model


def _covariance(settings, path: Path) -> tuple[str, float]:
    """The covariance the std come from and its scale; ``("stated", 1.0)`` when not written."""
    if "covariance" not in settings:
        if "covariance_scale" in settings:
            raise InputError(f"{path}: row {settings['covariance_scale'][1]}: covariance_scale "
                             f"without the setting covariance; write covariance = 'stated' or "
                             f"'scaled' with it")
        return "stated", 1.0
    basis, number = settings["covariance"]
    if basis not in COVARIANCES:
        raise InputError(f"{path}: row {number}: covariance {basis!r} is not one of "
                         f"{', '.join(COVARIANCES)}")
    if "covariance_scale" not in settings:
        raise InputError(f"{path}: row {number}: covariance {basis!r} without covariance_scale; "
                         f"write the factor on the std (1 when stated)")
    scale = _float(settings["covariance_scale"], "covariance_scale", path)
    if not scale > 0 or (basis == "stated" and scale != 1.0):
        raise InputError(f"{path}: row {settings['covariance_scale'][1]}: covariance_scale "
                         f"{scale!r} does not fit a {basis} covariance: 1 when stated, a "
                         f"positive sigma-hat/sigma when scaled")
    return basis, scale


def _model_error(settings, path: Path) -> ModelError | None:
    """The model error the file records, or None when it records none; one of the two settings
    without the other, a std that is not a finite number >= 0 or an empty source is refused."""
    given = [name for name in _MODEL_ERROR_SETTINGS if name in settings]
    if not given:
        return None
    fix = "identify again with the held-out check rather than editing an identified model"
    if len(given) == 1:
        other = next(name for name in _MODEL_ERROR_SETTINGS if name not in given)
        raise InputError(f"{path}: row {settings[given[0]][1]}: {given[0]} without {other}; a "
                         f"model error states its std and the check that measured it; {fix}")
    std = _float(settings["model_error_mm"], "model_error_mm", path)
    if std < 0:
        raise InputError(f"{path}: row {settings['model_error_mm'][1]}: model_error_mm is "
                         f"{std!r}, a std in mm is >= 0; {fix}")
    source, number = settings["model_error_source"]
    if not source.strip():
        raise InputError(f"{path}: row {number}: model_error_source is empty; it names the "
                         f"held-out check that measured model_error_mm; {fix}")
    return ModelError(std, source)


def _refuse_other_tables(path: Path) -> None:
    """Name a campaign's identified.csv (no metadata) as such, before the column check."""
    try:
        first = path.read_text(encoding="utf-8-sig").splitlines()[:1]
    except (OSError, UnicodeDecodeError):
        return  # read_table says what is wrong with the file
    header = tuple(next(csv.reader(first), []))
    if header == _CAMPAIGN_COLUMNS:
        raise InputError(
            f"{path} holds only the parameters ({', '.join(_CAMPAIGN_COLUMNS)}), not the robot, "
            f"frame and merges a prediction needs: write the identified model with python -m "
            f"testbed identify --measurements measurements.csv --scenario NAME --out {path.name}"
        )


def _cells(row, path: Path, unit: str, value: bool, combination: bool) -> None:
    """Refuse a row whose unit is not ``unit`` or that fills a cell its kind does not use."""
    number, kind, name, text, std, written_unit, stands_for = row
    used = {"value": value, "std": kind == "parameter", "combination": combination}
    for cell, content in zip(used, (text, std, stands_for), strict=True):
        if content and not used[cell]:
            raise InputError(f"{path}: row {number}: a {kind} row has no {cell} ({name} has "
                             f"{content!r}); leave the cell empty")
    if written_unit != unit:
        raise InputError(f"{path}: row {number}: the unit of {name} is "
                         f"{repr(unit) if unit else 'none'}, not {written_unit!r}; write "
                         f"{repr(unit) if unit else 'an empty cell'}")


def _settings(rows, path: Path) -> dict[str, tuple[str, int]]:
    """The settings by name: ``(value, row)``; every one once, the format first."""
    found: dict[str, tuple[str, int]] = {}
    for row in rows:
        number, _, name, value = row[:4]
        known = SETTINGS + _COVARIANCE_SETTINGS + _MODEL_ERROR_SETTINGS + _WEIGHT_SETTINGS
        if name not in known:
            raise InputError(f"{path}: row {number}: unknown setting {name!r}"
                             f"{did_you_mean(name, known)}; the settings are {', '.join(known)}")
        if name in found:
            raise InputError(f"{path}: row {number}: setting {name} appears twice (first in row "
                             f"{found[name][1]}); keep one")
        _cells(row, path, unit_of(name), True, False)
        found[name] = (value, number)
    if found.get("format", ("",))[0] != FORMAT:
        raise InputError(f"{path}: the setting format is {found.get('format', ('missing',))[0]!r}, "
                         f"not {FORMAT!r}: is this an identified model written by python -m "
                         f"testbed identify?")
    missing = [name for name in SETTINGS if name not in found]
    if missing:
        raise InputError(f"{path}: missing setting(s) {', '.join(missing)}; an identified model "
                         f"states every one of {', '.join(SETTINGS)}")
    if found["frame"][0] not in FRAMES:
        raise InputError(f"{path}: row {found['frame'][1]}: frame {found['frame'][0]!r} is not a "
                         f"frame; write one of {', '.join(FRAMES)}")
    return found


def _robot(settings, path: Path) -> RobotModel:
    """The robot the file names, checked to be the file the model was identified on."""
    label, number = settings["robot"]
    file = Path(label) if Path(label).is_absolute() else ASSETS_DIR.parent / label
    try:
        robot = load_robot(file if label else None)
    except ModelFileError as exc:
        raise InputError(f"{path}: row {number}: the robot {label!r} cannot be used: {exc}") from None
    if robot_sha256(robot.mjcf_path) != settings["robot_sha256"][0]:
        raise InputError(f"{path}: row {settings['robot_sha256'][1]}: the robot's model file "
                         f"{robot.mjcf_path} changed after the identification (its SHA-256 "
                         f"differs): its nominal geometry is no longer the one the parameters "
                         f"deviate from; identify again on the file as it is now")
    return robot


def _parameters(rows, robot: RobotModel, path: Path):
    """The parameter set (the robot's order), estimates, standard errors and combinations."""
    space, found = robot.parameters, {}
    for row in rows:
        number, _, name, value, std = row[:5]
        if name not in space.names:
            raise InputError(f"{path}: row {number}: {name!r} is not a parameter of "
                             f"{robot.mjcf_path.name}{did_you_mean(name, space.names)}")
        if name in found:
            raise InputError(f"{path}: row {number}: parameter {name} appears twice; keep one")
        _cells(row, path, space.spec(name).unit, True, True)
        if not row[6]:
            raise InputError(f"{path}: row {number}: {name} has no combination; write what it "
                             f"stands for (its own name when nothing merged into it)")
        error = _float((std, number), f"{name}'s std", path)
        if error < 0:
            raise InputError(f"{path}: row {number}: {name}'s std is negative ({error!r})")
        found[name] = (_float((value, number), name, path), error, row[6])
    if not found:
        raise InputError(f"{path}: no parameter rows; an identified model has at least one")
    params = robot.parameter_set(list(found))
    columns = list(zip(*(found[name] for name in params.names), strict=True))
    return params, np.array(columns[0]), np.array(columns[1]), tuple(columns[2])


def _dropped(rows, robot: RobotModel, params, path: Path, kind: str):
    """``(name, into)`` of the merged or unseen rows, checked against the kept parameters."""
    space, out = robot.parameters, []
    for row in rows:
        number, _, name = row[:3]
        if name not in space.names or name in params.names or name in dict(out):
            why = ("is identified" if name in params.names else "appears twice"
                   if name in space.names else f"is not a parameter of {robot.mjcf_path.name}")
            raise InputError(f"{path}: row {number}: {kind} {name!r} {why}")
        _cells(row, path, space.spec(name).unit, False, kind == "merged")
        into = row[6].split(" and ") if kind == "merged" else []
        strangers = [n for n in into if n not in params.names]
        if strangers:
            raise InputError(f"{path}: row {number}: {name} merges into {row[6]!r}, but "
                             f"{', '.join(map(repr, strangers))} is not an identified parameter")
        out.append((name, row[6]))
    return out


def _weight(settings, robot: RobotModel, path: Path) -> tuple[ArmWeight | None, bool]:
    """The model's weight and whether the file states it (no weight setting at all: not)."""
    given = [name for name in _WEIGHT_SETTINGS if name in settings]
    if not given:
        return None, False
    fix = "identify again rather than editing an identified model"
    gravity = _switch(settings, "gravity", path, f"the weight settings {', '.join(given)} need "
                      f"it; {fix}")
    needed = (["gravity"] + (list(_GRAVITY + _TOOL) + ["compensator"]) * gravity)
    law = gravity and _switch(settings, "compensator", path, f"gravity = 'on' needs it; {fix}")
    needed += list(_COMPENSATOR) * bool(law)
    extra = [name for name in given if name not in needed]
    if extra:
        raise InputError(f"{path}: row {settings[extra[0]][1]}: {extra[0]} is set, but the "
                         f"model has no such weight ({'gravity' if not gravity else 'compensator'} "
                         f"= 'off'); delete the row, or {fix}")
    missing = [name for name in needed if name not in settings]
    if missing:
        raise InputError(f"{path}: missing weight setting(s) {', '.join(missing)} of a model with "
                         f"gravity = 'on'; {fix}")
    if not gravity:
        return None, True
    number = {name: _float(settings[name], name, path) for name in needed[1:]
              if name not in ("compensator", "compensator.joint")}
    try:
        tool = ToolMass(number["tool.mass_kg"], tuple(number[name] for name in _TOOL[1:]))
        masses = GravityModel.from_robot(robot, tool)
        masses = dataclasses.replace(masses, gravity_m_per_s2=np.array(
            [number[name] for name in _GRAVITY]))
        compensator = _compensator(settings, number, robot, path) if law else None
    except (InputError, ModelFileError) as exc:
        raise InputError(f"{path}: the weight settings are not a weight the model can carry: "
                         f"{exc}; {fix}") from None
    return ArmWeight(masses, compensator), True


def _switch(settings, name: str, path: Path, why: str) -> bool:
    """An on/off setting: True for ``on``; missing or another word is refused."""
    if name not in settings:
        raise InputError(f"{path}: missing setting {name} ('on' or 'off'): {why}")
    value, number = settings[name]
    if value not in _SWITCH:
        raise InputError(f"{path}: row {number}: {name} is {value!r}; write 'on' or 'off'")
    return value == "on"


def _compensator(settings, number, robot: RobotModel, path: Path) -> WeightCompensator:
    """The weight compensator's law the settings state, on a joint of the robot."""
    joint, row = settings["compensator.joint"]
    if joint not in robot.joint_names:
        raise InputError(f"row {row}: compensator.joint {joint!r} is not a joint of "
                         f"{robot.mjcf_path.name} ({', '.join(robot.joint_names)})")
    return WeightCompensator(robot.joint_names.index(joint), number["compensator.reference_rad"],
                             number["compensator.torque_Nm"],
                             number["compensator.rate_Nm_per_rad"], number["compensator.share"])


def _correlation(rows, params, path: Path) -> np.ndarray | None:
    """The correlation matrix of the correlation rows: every pair once, or None without rows."""
    if not rows:
        return None
    names, p = params.names, len(params)
    matrix, seen = np.eye(p), {}
    for row in rows:
        number, _, name, value = row[:4]
        pair = name.split(_PAIR)
        strangers = [n for n in pair if n not in names]
        if len(pair) != 2 or strangers or pair[0] == pair[1]:
            raise InputError(f"{path}: row {number}: correlation {name!r} is not a pair of two "
                             f"identified parameters joined by {_PAIR!r} (a1{_PAIR}d1)")
        i, j = sorted(names.index(n) for n in pair)
        if (i, j) in seen:
            raise InputError(f"{path}: row {number}: the correlation of {names[i]} and "
                             f"{names[j]} appears twice (first in row {seen[i, j]}); keep one")
        _cells(row, path, "", True, False)
        r = _float((value, number), f"correlation {name}", path)
        if abs(r) > 1:
            raise InputError(f"{path}: row {number}: correlation {name} is {r!r}, outside [-1, 1]")
        matrix[i, j] = matrix[j, i] = r
        seen[i, j] = number
    missing = [f"{names[i]}{_PAIR}{names[j]}" for i in range(p) for j in range(i + 1, p)
               if (i, j) not in seen]
    if missing:
        raise InputError(f"{path}: missing correlation(s) {', '.join(missing[:4])}"
                         f"{' …' if len(missing) > 4 else ''}: a model states every pair of its "
                         f"parameters or none; identify again rather than editing the file")
    if np.linalg.eigvalsh(matrix)[0] < -_CORRELATION_TOLERANCE:
        raise InputError(f"{path}: the correlation rows are not a correlation matrix (it has a "
                         f"negative eigenvalue, {np.linalg.eigvalsh(matrix)[0]:.3g}); identify "
                         f"again rather than editing the file")
    return matrix


def _check_registration(rows, model: IdentifiedModel, path: Path) -> None:
    """Refuse registration rows a base-frame model has, a tracker one lacks, or that disagree."""
    registration = model.registration
    if registration is None:
        if rows:
            raise InputError(f"{path}: row {rows[0][0]}: a base-frame model has no registration; "
                             f"delete the registration rows, or write frame = 'tracker'")
        return
    expected = dict(zip(_REGISTRATION, [*registration.six.values(),
                                       *registration.transform.ravel()], strict=True))
    seen: set[str] = set()
    for row in rows:
        number, _, name, value = row[:4]
        if name not in expected or name in seen:
            raise InputError(f"{path}: row {number}: registration entry {name!r} is "
                             f"{'repeated' if name in seen else 'unknown'}; the entries are "
                             f"{', '.join(_REGISTRATION)}, once each")
        seen.add(name)
        _cells(row, path, unit_of(name), True, False)
        written = _float((value, number), name, path)
        if abs(written - expected[name]) > _REGISTRATION_TOLERANCE:
            raise InputError(f"{path}: row {number}: registration {name} is {written!r}, but the "
                             f"parameter rows give {expected[name]!r}: the file was edited; "
                             f"identify again rather than editing an identified model")
    missing = [name for name in _REGISTRATION if name not in seen]
    if missing:
        raise InputError(f"{path}: missing registration entries {', '.join(missing)}")


def _float(cell: tuple[str, int], what: str, path: Path) -> float:
    """A finite number from a ``(text, row)`` cell, or an error naming the row."""
    text, number = cell
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not np.isfinite(value):
        raise InputError(f"{path}: row {number}, {what}: {describe_bad_cell(text)}")
    return value
