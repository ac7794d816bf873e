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
                as ``[tracker] rotation_deg``; zeros for the base frame)
parameter       an identified parameter: ``value`` its estimate, ``std`` its standard error,
                ``unit`` its unit, ``combination`` what it stands for (``d1 + base.z_mm`` when
                the base's z merged into d1; its own name when nothing did)
merged          a candidate the minimal set dropped: ``combination`` the parameters it merged
                into (``d1``; several joined by `` and ``); held at nominal
unseen          a candidate no measurement sees; held at nominal
registration    tracker frame only: the base frame in the tracker frame found
                (:mod:`~testbed.estimator.registration`), the six numbers ``x_mm … rot_z_deg``
                and the transform's entries ``T11 … T44``; they follow from the parameter rows,
                and a file where they do not (an edited estimate) is refused
==============  =================================================================================

Cells a row does not use are empty (``std`` outside parameter rows, ``value`` of merged and unseen
rows, ``combination`` outside parameter and merged rows); ``unit`` is the number's, or empty.
Numbers are written with full precision (``repr``): a file read back gives the same model bit for
bit, and writing it again gives the same bytes. The reader
(:func:`~testbed.estimator.identified_model_reader.read_identified_model`) refuses anything else.
"""

from __future__ import annotations

import csv
import hashlib
from pathlib import Path

from testbed.atomic import atomic_path
from testbed.estimator.identified_model import IdentifiedModel
from testbed.estimator.registration import SIX

FORMAT = "testbed-identified-1"
COLUMNS = ("kind", "name", "value", "std", "unit", "combination")
KINDS = ("setting", "parameter", "merged", "unseen", "registration")
PLACEMENT = ("frame.x_mm", "frame.y_mm", "frame.z_mm", "frame.rot_x_deg", "frame.rot_y_deg",
             "frame.rot_z_deg")
SETTINGS = ("format", "scenario", "robot", "robot_sha256", "frame") + PLACEMENT
TRANSFORM = tuple(f"T{row}{column}" for row in range(1, 5) for column in range(1, 5))
REGISTRATION = SIX + TRANSFORM


def write_identified_model(path: str | Path, model: IdentifiedModel) -> None:
    """Write ``identified.csv`` atomically (never half-written)."""
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8", newline="") as file:
        writer = csv.writer(file, lineterminator="\n")
        writer.writerow(COLUMNS)
        writer.writerows(identified_rows(model))


def identified_rows(model: IdentifiedModel) -> list[tuple[str, ...]]:
    """The table's rows after the header, as text, in the order of the module's table."""
    placement = (*model.frame_position_mm, *model.frame_rotation_deg)
    settings = {"format": FORMAT, "scenario": model.scenario, "robot": model.robot_label,
                "robot_sha256": robot_sha256(model.robot.mjcf_path), "frame": model.frame_name}
    rows = [("setting", name, value, "", "", "") for name, value in settings.items()]
    rows += [("setting", name, _number(value), "", unit_of(name), "")
             for name, value in zip(PLACEMENT, placement, strict=True)]
    rows += [("parameter", name, _number(value), _number(std), unit, combination)
             for name, value, std, unit, combination in zip(
                 model.parameters.names, model.estimate, model.std, model.parameters.units,
                 model.combinations, strict=True)]
    space = model.parameters.space
    rows += [("merged", name, "", "", space.spec(name).unit, into) for name, into in model.merged]
    rows += [("unseen", name, "", "", space.spec(name).unit, "") for name in model.unseen]
    registration = model.registration
    if registration is not None:
        values = [*registration.six.values(), *registration.transform.ravel()]
        rows += [("registration", name, _number(value), "", unit_of(name), "")
                 for name, value in zip(REGISTRATION, values, strict=True)]
    return rows


def unit_of(name: str) -> str:
    """The unit of a placement setting or registration entry: ``mm``, ``deg`` or ``""``."""
    if name in TRANSFORM:
        return "mm" if name[2] == "4" and name[1] != "4" else ""
    return name.rsplit("_", 1)[1] if name in PLACEMENT + SIX else ""


def robot_sha256(path: Path) -> str:
    """The SHA-256 of a robot's model file, hexadecimal."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _number(value) -> str:
    return repr(float(value))
