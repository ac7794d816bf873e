"""The parameters of a robot, derived from its kinematic tree, and their names.

A parameter is the *deviation* of one attribute of the nominal model (or, for a compliance, the
compliance itself, whose nominal value is zero in the rigid geometric model). For a chain of n
joints (placement i = 0 … n-1 is the body of joint i+1 in its parent body, placement n the tool body
in the last link, placements n+1 … n+T the tool's T target sites, ``smr`` first, then the sites
named ``smr_<name>`` in the file's order), the generic names are:

- ``j2.x_mm`` ``j2.y_mm`` ``j2.z_mm``: translation of joint 2's placement along its parent body's
  axes, in [mm]; ``tool.x_mm`` …, ``smr.x_mm`` … the same for the tool body and the SMR site
  (``smr_b.x_mm`` … for a further target site ``smr_b``, in the tool body's frame too);
- ``j2.rot_x_rad`` (and the other axis perpendicular to the joint axis; ``rot_u``/``rot_v`` for a
  joint axis that is not a coordinate axis): the placement turned about that axis of the joint's
  frame at zero joint value (its body's frame, moved by ``-ref`` along the joint if it has a
  ``ref``), about the joint's anchor, in [rad]; the first of the two turns first;
- ``j2.offset_rad`` (``j2.offset_mm`` for a slide): the joint's zero offset; the true joint value is
  the commanded one plus the offset;
- ``j2.k``: the joint's compliance, in [rad/(N*m)] (a slide's in [m/N]) (Wu et al. eq. 6);
- ``j2.k_mass`` (kind ``mass``): what the joint's sag under the links' and the tool's weight
  shows beyond ``j2.k`` with the model's nominal masses, in [rad/(N*m)] ([m/N]): the joint deflects
  by ``-j2.k_mass * g_2`` more, g the nominal gravity torque it holds. Masses ``s`` times the
  nominal ones give ``j2.k_mass = j2.k * (s - 1)``: the product of compliance and mass error that
  position data see (gravity is linear in the masses, the sag is the compliance times it), kept
  apart from ``j2.k`` by the external loads, which do not scale with the masses;
- ``base.x_mm`` ``base.y_mm`` ``base.z_mm`` ``base.rot_x_rad`` ``base.rot_y_rad``
  ``base.rot_z_rad`` (kind ``frame``, every robot): the robot base frame's placement in its nominal
  placement, as the tracker sees it: a base-frame point p is at Rx(a) Ry(b) Rz(c) p + (x, y, z) in
  the nominal base frame (docs/cell.md, "Tracker frame"). They exist for measurements in the
  tracker's own frame; the robot itself does not depend on them.

A model file may name parameters its own way, in its ``<custom>`` text ``testbed:aliases`` (the
KR 270's ``d1 … d6``, ``theta1 … theta6``, ``k1 … k6``) and ``testbed:sets`` (``paper9`` …;
:mod:`testbed.robot.model_file`): those names are then the ones printed and written, and the paper's
notation (``Δa2``, ``Δθ3``) is read too. Within a kind (in the order of :data:`KINDS`), parameters
with an alias come first, in the order of the model's alias table, so a KR 270 set's columns
come in the paper's order.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from testbed.errors import ParameterError

KINDS = ("length", "rotation", "offset", "frame", "compliance", "mass")  # the order of kinds in every space
FRAME_NAMES = ("base.x_mm", "base.y_mm", "base.z_mm", "base.rot_x_rad", "base.rot_y_rad",
               "base.rot_z_rad")
_AXIS_NAMES = "xyz"


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter.

    Attributes:
        name: The name printed and written: the model's alias if it has one, else ``generic``.
        generic: The name derived from the kinematic tree, e.g. ``"j3.x_mm"``.
        kind: ``"length"``, ``"rotation"``, ``"offset"``, ``"frame"``, ``"compliance"`` or
            ``"mass"``.
        unit: Unit of its value at every boundary.
        index: For a length, the placement it shifts (0 … n-1 joints, n the tool body, n+1 … the
            target sites, ``smr`` first);
            for the other kinds, the joint (0 … n-1).
        axis: For a length, the coordinate of the shift (0 = x, 1 = y, 2 = z) in the parent body's
            frame; for a rotation, which of the joint's two perpendicular axes (0 or 1).
        label: The paper's notation, e.g. ``"Δa2"``, ``"Δθ3"`` (the name when there is none).
    """

    name: str
    generic: str
    kind: str
    unit: str
    index: int
    axis: int = -1
    label: str = ""


def derive_specs(joint_axes: np.ndarray, prismatic: np.ndarray, has_tool: bool,
                 targets: tuple[str, ...] = ("smr",)):
    """Every parameter of a chain with its generic name, and the joints' rotation axes.

    ``targets`` are the tool's target sites, ``smr`` first (placements n+1 …).

    Returns:
        ``(rotation_axes (n, 2, 3), specs)``, the specs in chain order within each kind.
    """
    rotation_axes, rotation_names = _perpendicular_axes(joint_axes)
    return rotation_axes, _generic_specs(prismatic, rotation_names, has_tool, targets)


def name_specs(generic: list[ParameterSpec], aliases: Mapping[str, str]) -> tuple[ParameterSpec, ...]:
    """The specs ordered and named: by kind, aliased ones first in the alias table's order.

    Raises:
        ParameterError: an alias names no parameter.
    """
    by_generic = {spec.generic: spec for spec in generic}
    unknown = sorted(set(aliases.values()) - set(by_generic))
    if unknown:
        raise ParameterError(
            f"aliases name unknown parameters {', '.join(unknown)}; the robot's parameters are "
            f"{', '.join(by_generic)}"
        )
    first_alias: dict[str, str] = {}
    for alias, target in aliases.items():
        first_alias.setdefault(target, alias)
    rank = {target: i for i, target in enumerate(first_alias)}
    kind_rank = {kind: i for i, kind in enumerate(KINDS)}
    order = sorted(range(len(generic)), key=lambda i: (
        kind_rank[generic[i].kind], rank.get(generic[i].generic, len(rank) + i)))
    return tuple(_named(generic[i], first_alias.get(generic[i].generic)) for i in order)


def _perpendicular_axes(axes: np.ndarray) -> tuple[np.ndarray, list[tuple[str, str]]]:
    """Two unit axes perpendicular to each joint axis, and their names in parameter names.

    A coordinate axis (±x, ±y, ±z) gets the two other coordinate axes; any other axis ω gets
    u = e × ω / |e × ω| with e the coordinate axis least aligned with ω, and v = ω × u.
    """
    out = np.empty((len(axes), 2, 3))
    names = []
    for j, axis in enumerate(axes):
        axis = axis / np.linalg.norm(axis)
        aligned = np.flatnonzero(np.abs(axis) == 1.0)
        if aligned.size == 1:
            others = [c for c in range(3) if c != aligned[0]]
            out[j] = np.eye(3)[others]
            names.append((_AXIS_NAMES[others[0]], _AXIS_NAMES[others[1]]))
            continue
        u = np.cross(np.eye(3)[np.argmin(np.abs(axis))], axis)
        u /= np.linalg.norm(u)
        out[j] = (u, np.cross(axis, u))
        names.append(("u", "v"))
    return out, names


def _generic_specs(prismatic, rotation_names, has_tool: bool,
                   targets: tuple[str, ...]) -> list[ParameterSpec]:
    n = len(prismatic)
    placements = [(f"j{i + 1}", i) for i in range(n)]
    if has_tool:
        placements.append(("tool", n))
    placements += [(target, n + 1 + t) for t, target in enumerate(targets)]
    specs = [ParameterSpec(f"{prefix}.{_AXIS_NAMES[c]}_mm", f"{prefix}.{_AXIS_NAMES[c]}_mm", "length",
                           "mm", index, c)
             for prefix, index in placements for c in range(3)]
    for j, pair in enumerate(rotation_names):
        specs += [ParameterSpec(f"j{j + 1}.rot_{a}_rad", f"j{j + 1}.rot_{a}_rad", "rotation", "rad",
                                j, c) for c, a in enumerate(pair)]
    for j, slide in enumerate(prismatic):
        unit = "mm" if slide else "rad"
        name = f"j{j + 1}.offset_{unit}"
        specs.append(ParameterSpec(name, name, "offset", unit, j))
    specs += [ParameterSpec(name, name, "frame", name.rsplit("_", 1)[1], -1, c)
              for c, name in enumerate(FRAME_NAMES)]
    for kind, suffix in (("compliance", "k"), ("mass", "k_mass")):
        specs += [ParameterSpec(f"j{j + 1}.{suffix}", f"j{j + 1}.{suffix}", kind,
                                "m/N" if slide else "rad/(N*m)", j)
                  for j, slide in enumerate(prismatic)]
    return specs


def _named(spec: ParameterSpec, alias: str | None) -> ParameterSpec:
    name = alias or spec.generic
    label = name if spec.kind in ("compliance", "mass") or alias is None else "Δ" + _greek(name)
    return ParameterSpec(name, spec.generic, spec.kind, spec.unit, spec.index, spec.axis, label)


def _greek(name: str) -> str:
    return name.replace("theta", "θ")


def accepted_spellings(specs: tuple[ParameterSpec, ...], aliases: Mapping[str, str]) -> dict[str, int]:
    """Every accepted spelling -> position: printed, generic and alias names, and Δ-notation."""
    by_generic = {spec.generic: i for i, spec in enumerate(specs)}
    lookup: dict[str, int] = {}
    written = [(spec.generic, i) for i, spec in enumerate(specs)]
    written += [(alias, by_generic[target]) for alias, target in aliases.items()]
    for alias, target in aliases.items():
        written += [("Δ" + alias, by_generic[target]), ("Δ" + _greek(alias), by_generic[target])]
    for spelling, i in written:
        if lookup.setdefault(spelling, i) != i:
            raise ParameterError(f"the name '{spelling}' is used for two parameters; rename one")
    return lookup
