"""The work cell and the tracker's placement on a robot: stated in its folder, or the KR 270's scaled.

The named scenarios place the tracker and the cell's obstacles where they suit the KR 270
(docs/cell.md: the head 4 m out at (3500, −2000, 1500) mm, a table and a fence two metres from
A1). On another robot, a placement left as the named scenario has it is (docs/cell.md, "The cell
on any robot"):

- the robot's own where its folder states it: ``<model>.cell.toml`` beside the model file
  ``<model>.xml`` (as menagerie's ``scene.xml`` is; :func:`cell_file`), with a ``[tracker]``
  table of the placement keys (``position_mm``, ``rotation_deg`` or ``transform``) and a
  ``[cell]`` table of any of its keys, read as a campaign configuration reads them;
- else the KR 270's, scaled about the robot's base by the ratio of the reaches
  (:func:`~testbed.scenario.scaling.reach_ratio`): every obstacle's centre and size and the
  tracker head's position. The tracker's own sizes (head, tripod), the clearances, the beam's
  standoff in the tool's nest and every angle are no sizes of the robot and stay.

A value the user set is used as given. For the KR 270 the ratio is exactly 1 and its folder
states nothing, so its cell is the named one, bit for bit.
"""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path
from typing import TYPE_CHECKING

from testbed.errors import InputError
from testbed.scenario.cell_spec import Box, CellSpec, Cylinder, Sphere
from testbed.scenario.scaling import reach_ratio
from testbed.scenario.tracker import TrackerSpec
from testbed.scenario.tracker_transform import tracker_table
from testbed.toml_io import read_table, read_toml

if TYPE_CHECKING:  # the robot model imports MuJoCo; a scenario is read without it
    from testbed.robot.robot_model import RobotModel

_CELL_SUFFIX = ".cell.toml"  # ur5e.xml states its cell in ur5e.cell.toml
_TRACKER_PLACEMENT = ("position_mm", "rotation_rad")  # fields; TOML: position_mm, rotation_deg
_TRACKER_KEYS = ("position_mm", "rotation_deg", "transform")
_OBSTACLES = ("boxes", "cylinders", "spheres")


@dataclasses.dataclass(frozen=True)
class RobotCell:
    """What a robot's folder states of its cell (:func:`cell_file`); empty where it states none.

    Attributes:
        path: The file, or None.
        tracker: The tracker fields it sets, by field name.
        cell: The cell fields it sets, by field name.
    """

    path: Path | None = None
    tracker: dict = dataclasses.field(default_factory=dict)
    cell: dict = dataclasses.field(default_factory=dict)


def cell_file(robot: RobotModel) -> Path:
    """Where the robot's folder states its cell: ``<model>.cell.toml`` beside ``<model>.xml``."""
    return robot.mjcf_path.with_suffix(_CELL_SUFFIX)


def stated_cell(robot: RobotModel) -> RobotCell:
    """The cell the robot's folder states (:func:`cell_file`).

    Raises:
        InputError: the file is no valid TOML, has a section other than ``[tracker]`` and
            ``[cell]``, a ``[tracker]`` key that is no placement, or a value its table refuses,
            naming the file.
    """
    return _stated(cell_file(robot))


@functools.lru_cache(maxsize=16)
def _stated(path: Path) -> RobotCell:
    if not path.is_file():
        return RobotCell()
    data = read_toml(path)
    source = str(path)
    unknown = sorted(set(data) - {"tracker", "cell"})
    if unknown:
        raise InputError(f"{source}: unknown section [{unknown[0]}]; a robot's cell file holds "
                         f"[tracker] (where the tracker stands) and [cell] (its obstacles)")
    tracker_given = data.get("tracker", {})
    if not isinstance(tracker_given, dict):
        raise InputError(f"{source}: [tracker] must be a table, got {tracker_given!r}")
    other = sorted(set(tracker_given) - set(_TRACKER_KEYS))
    if other:
        raise InputError(f"{source}: [tracker] {other[0]} is not the tracker's placement; a "
                         f"robot's cell file places the tracker ({', '.join(_TRACKER_KEYS)}), the "
                         f"scenario says how it errs")
    tracker = read_table(TrackerSpec(), tracker_table(tracker_given, source, path.parent), source,
                         "tracker")
    cell = read_table(CellSpec(), data.get("cell", {}), source, "cell")
    if cell.mjcf and not Path(cell.mjcf).is_absolute():
        cell = dataclasses.replace(cell, mjcf=str((path.parent / cell.mjcf).resolve()))
    tracker_keys = {k for k in tracker_given}
    tracker_fields = [f for f in _TRACKER_PLACEMENT
                      if "transform" in tracker_keys or _toml_key(f) in tracker_keys]
    cell_fields = [f.name for f in dataclasses.fields(CellSpec)
                   if _toml_key(f.name) in data.get("cell", {})]
    return RobotCell(path, {f: getattr(tracker, f) for f in tracker_fields},
                     {f: getattr(cell, f) for f in cell_fields})


def _toml_key(field_name: str) -> str:
    return "rotation_deg" if field_name == "rotation_rad" else field_name


def tracker_on_robot(tracker: TrackerSpec, named: TrackerSpec, robot: RobotModel) -> TrackerSpec:
    """``tracker`` on ``robot``: its placement, where left as ``named`` has it, the robot's own
    (:func:`stated_cell`) or the named head's position scaled by reach (the rotation kept)."""
    if (tracker.position_mm, tracker.rotation_rad) != (named.position_mm, named.rotation_rad):
        return tracker
    stated = stated_cell(robot).tracker
    if stated:
        return dataclasses.replace(tracker, **stated)
    ratio = reach_ratio(robot)
    if ratio == 1.0:
        return tracker
    return dataclasses.replace(tracker, position_mm=_times(tracker.position_mm, ratio))


def cell_on_robot(cell: CellSpec | None, named: CellSpec | None,
                  robot: RobotModel) -> CellSpec | None:
    """``cell`` on ``robot``: each key left as ``named`` has it the robot's own
    (:func:`stated_cell`), else, for the obstacles, the named ones scaled by reach about the base;
    a cell the named scenario does not have (None) is the user's and used as given."""
    if cell is None or named is None:
        return cell
    stated = stated_cell(robot).cell
    changes = {name: value for name, value in stated.items()
               if getattr(cell, name) == getattr(named, name)}
    ratio = reach_ratio(robot)
    if ratio != 1.0:
        for name in _OBSTACLES:
            if name not in changes and getattr(cell, name) == getattr(named, name):
                changes[name] = tuple(_scaled(o, ratio) for o in getattr(cell, name))
    return dataclasses.replace(cell, **changes) if changes else cell


def _scaled(obstacle: Box | Cylinder | Sphere, ratio: float) -> Box | Cylinder | Sphere:
    """The obstacle's place and size times ``ratio`` (about the base's origin); its turn kept."""
    if isinstance(obstacle, Box):
        return dataclasses.replace(obstacle, centre_mm=_times(obstacle.centre_mm, ratio),
                                   half_size_mm=_times(obstacle.half_size_mm, ratio))
    if isinstance(obstacle, Cylinder):
        return dataclasses.replace(obstacle, centre_xy_mm=_times(obstacle.centre_xy_mm, ratio),
                                   radius_mm=float(obstacle.radius_mm) * ratio,
                                   z_range_mm=_times(obstacle.z_range_mm, ratio))
    return dataclasses.replace(obstacle, centre_mm=_times(obstacle.centre_mm, ratio),
                               radius_mm=float(obstacle.radius_mm) * ratio)


def _times(values, ratio: float) -> tuple[float, ...]:
    return tuple(float(v) * ratio for v in values)
