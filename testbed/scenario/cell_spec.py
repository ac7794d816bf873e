"""The work cell of a scenario: its obstacles and clearances (``[cell]`` in TOML; docs/cell.md).

The cell is what the robot must not hit (C5, with ``clearance_mm``) and what must not cross the
tracker's beam (C6, with ``beam_clearance_mm``): the floor, boxes, vertical cylinders and spheres,
given in the robot base frame in [mm], and optionally a user's own MJCF file of fixed geometry.
The tracker itself (its head and tripod) stands where ``[tracker] position_mm`` puts it; its sizes
are here. :mod:`testbed.cell` builds the MuJoCo scene from this and checks poses against it.

In TOML, each obstacle is a table of an array::

    [cell]
    boxes = [{name = "table", centre_mm = [2000, 1300, 400], half_size_mm = [600, 400, 400]}]
    cylinders = [{name = "pillar", centre_xy_mm = [0, 2500], radius_mm = 200, z_range_mm = [0, 3000]}]
    spheres = [{name = "lamp", centre_mm = [1000, -1000, 2500], radius_mm = 100}]
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from testbed.scenario.tracker import xyz_rotation
from testbed.setting_values import check_angles_deg, check_real, check_reals, is_real, refuse
from testbed.toml_io import toml_key


def _key(kind: str, name) -> str:
    """How messages name an obstacle's keys (``box 'table'``), after checking its name."""
    if not isinstance(name, str) or not name.strip():
        refuse(f"{kind} name", name, "must be a non-empty string", "name the obstacle, e.g. 'table'")
    return f"{kind} '{name}'"


@dataclass(frozen=True)
class Box:
    """A box obstacle: centre ± half-size along its own axes.

    Attributes:
        name: What messages call it.
        centre_mm: Its centre in the base frame, in [mm].
        half_size_mm: Its half-sizes along its axes, each > 0, in [mm].
        rotation_rad: Its axes' rotation R = Rx(a) Ry(b) Rz(c), in [rad] (``rotation_deg`` in
            TOML, in [deg]); zero for axes parallel to the base frame's.
    """

    name: str
    centre_mm: tuple[float, float, float]
    half_size_mm: tuple[float, float, float]
    rotation_rad: tuple[float, float, float] = field(
        default=(0.0, 0.0, 0.0), metadata=toml_key("rotation_deg", degrees=True))

    def __post_init__(self) -> None:
        key = _key("box", self.name)
        check_reals(f"{key} centre_mm", self.centre_mm, 3, "mm", "give the centre [x, y, z]")
        sizes = check_reals(f"{key} half_size_mm", self.half_size_mm, 3, "mm",
                            "give the half-sizes [hx, hy, hz]")
        if not np.all(sizes > 0):
            refuse(f"{key} half_size_mm", self.half_size_mm, "must be three numbers > 0 [mm]",
                   "give the half-sizes (half the box's length, width and height)")
        check_angles_deg(f"{key} rotation_deg", self.rotation_rad,
                         "give the box axes' rotation [a, b, c], R = Rx(a) Ry(b) Rz(c)")

    @property
    def rotation(self) -> np.ndarray:
        """The box axes in the base frame, shape (3, 3)."""
        return xyz_rotation(np.asarray(self.rotation_rad, dtype=float))


@dataclass(frozen=True)
class Cylinder:
    """A vertical cylinder obstacle (a pillar, a post).

    Attributes:
        name: What messages call it.
        centre_xy_mm: Its axis' (x, y) in the base frame, in [mm].
        radius_mm: Its radius, > 0, in [mm].
        z_range_mm: Its bottom and top heights, bottom < top, in [mm].
    """

    name: str
    centre_xy_mm: tuple[float, float]
    radius_mm: float
    z_range_mm: tuple[float, float]

    def __post_init__(self) -> None:
        key = _key("cylinder", self.name)
        check_reals(f"{key} centre_xy_mm", self.centre_xy_mm, 2, "mm", "give the axis' [x, y]")
        check_real(f"{key} radius_mm", self.radius_mm, 0.0, low_open=True, unit="mm",
                   fix="give the cylinder's radius")
        low, high = check_reals(f"{key} z_range_mm", self.z_range_mm, 2, "mm",
                                "give the bottom and top heights [z_bottom, z_top]")
        if not low < high:
            refuse(f"{key} z_range_mm", self.z_range_mm, "has its bottom not below its top",
                   "give [z_bottom, z_top] with z_bottom < z_top")


@dataclass(frozen=True)
class Sphere:
    """A sphere obstacle.

    Attributes:
        name: What messages call it.
        centre_mm: Its centre in the base frame, in [mm].
        radius_mm: Its radius, > 0, in [mm].
    """

    name: str
    centre_mm: tuple[float, float, float]
    radius_mm: float

    def __post_init__(self) -> None:
        key = _key("sphere", self.name)
        check_reals(f"{key} centre_mm", self.centre_mm, 3, "mm", "give the centre [x, y, z]")
        check_real(f"{key} radius_mm", self.radius_mm, 0.0, low_open=True, unit="mm",
                   fix="give the sphere's radius")


@dataclass(frozen=True)
class CellSpec:
    """The work cell of a scenario (``[cell]`` in TOML); the defaults are docs/cell.md's.

    Attributes:
        floor: Whether the base plane z = 0 is a floor the robot must not reach (the robot's
            base, which stands on it, excepted).
        clearance_mm: C5, the least distance between the robot and the cell, and between
            links that are not adjacent, >= 0, in [mm].
        beam_clearance_mm: C6, the least distance between the beam and any geometry, > 0 (the
            beam itself is a few mm wide), in [mm].
        beam_standoff_mm: The beam's last stretch before the SMR centre, where the tool's nest
            holds the SMR, that C6 does not check (C7 decides whether the beam enters the
            SMR's opening there), >= 0, in [mm]. 50 mm clears the KR 270's tool by more than
            the beam clearance for every beam inside the 30° acceptance cone.
        tracker_head_radius_mm: The tracker head, a sphere about the beam's pivot, >= 0 (0 for
            none), in [mm].
        tripod_radius_mm: The tripod, a vertical cylinder from the floor up to the head, >= 0
            (0 for none), in [mm].
        boxes: Box obstacles.
        cylinders: Vertical cylinder obstacles.
        spheres: Sphere obstacles.
        mjcf: An MJCF file of the user's own fixed geometry (no joints), added to the scene: its
            colliding geoms are obstacles; relative to the TOML file's folder; "" for none.
        keep_probability: The probability, in [0.5, 1), with which each planned pose must keep
            C5-C7 in the cell as it will be on the day: the nominal cell moved by the spreads
            ``[truth]`` states and sagged as the model predicts (:mod:`testbed.cell.margins`).
    """

    floor: bool = True
    clearance_mm: float = 20.0
    beam_clearance_mm: float = 10.0
    beam_standoff_mm: float = 50.0
    tracker_head_radius_mm: float = 150.0
    tripod_radius_mm: float = 150.0
    boxes: tuple[Box, ...] = ()
    cylinders: tuple[Cylinder, ...] = ()
    spheres: tuple[Sphere, ...] = ()
    mjcf: str = ""
    keep_probability: float = 0.99

    def __post_init__(self) -> None:
        if not isinstance(self.floor, bool):
            refuse("[cell] floor", self.floor, "must be true or false", "say whether there is a floor")
        check_real("[cell] clearance_mm", self.clearance_mm, 0.0, unit="mm",
                   fix="give the least distance of the robot from the cell and from itself")
        check_real("[cell] beam_clearance_mm", self.beam_clearance_mm, 0.0, low_open=True,
                   unit="mm", fix="give the least distance of the beam from any geometry, e.g. 10")
        for key, fix in (("beam_standoff_mm", "give the length of the beam inside the SMR's nest"),
                         ("tracker_head_radius_mm", "give the head's radius, 0 for none"),
                         ("tripod_radius_mm", "give the tripod's radius, 0 for none")):
            check_real(f"[cell] {key}", getattr(self, key), 0.0, unit="mm", fix=fix)
        for key, kind in (("boxes", Box), ("cylinders", Cylinder), ("spheres", Sphere)):
            value = getattr(self, key)
            if not isinstance(value, tuple) or not all(isinstance(v, kind) for v in value):
                refuse(f"[cell] {key}", value, f"must be a list of {kind.__name__} obstacles",
                       f"give a list of {key} tables")
        names = [o.name for o in self.obstacles]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            refuse("[cell] obstacle names", twice, "name more than one obstacle",
                   "give every box, cylinder and sphere a name of its own")
        if not isinstance(self.mjcf, str):
            refuse("[cell] mjcf", self.mjcf, "must be a string", "give a path, or '' for none")
        p = self.keep_probability
        if not (is_real(p) and 0.5 <= p < 1.0):
            refuse("[cell] keep_probability", p, "must be a probability in [0.5, 1)",
                   "give the probability with which each pose must keep C5-C7 in the real cell, "
                   "e.g. 0.99 (docs/cell.md, \"Margins\")")
        object.__setattr__(self, "keep_probability", float(p))

    @property
    def obstacles(self) -> tuple[Box | Cylinder | Sphere, ...]:
        """Every obstacle the table lists: boxes, then cylinders, then spheres."""
        return self.boxes + self.cylinders + self.spheres


DEFAULT_CELL = CellSpec(boxes=(
    Box("fixture table", (2000.0, 1300.0, 400.0), (600.0, 400.0, 400.0)),
    Box("safety fence", (-1900.0, 0.0, 1000.0), (25.0, 3000.0, 1000.0)),
))
"""The default cell of docs/cell.md: table and fence; the floor and the tracker on its tripod."""
