"""The parameter space of a robot: every parameter in a fixed order, its named sets, and the
ordered sets drawn from it (the columns of an observation matrix).

What the parameters are and how they are named is :mod:`testbed.robot.parameter_names`. Generic
named sets exist for every robot: ``geometric`` (every joint placement, zero offset and the SMR: the
full list for identifiability analysis), ``placements``, ``offsets``, ``smr``, ``compliances``,
``masses`` (every joint's ``k_mass``) and ``base_frame`` (the base frame's placement as a tracker
in its own frame sees it); a model file adds its own (the KR 270's ``paper9``, ``geometric12``,
``elastostatic5``, ``elastostatic6``). A selection is a named set, a ``+``-union of sets and
names, or a list of names.
In a union, the family ``mass`` stands for the ``k_mass`` of every compliance the union selects:
``paper9+elastostatic5+mass`` identifies how the weight's sag differs from the nominal masses' at
the joints whose springs are identified (a rigid joint does not sag, whatever the masses).
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from testbed.errors import ParameterError
from testbed.robot.parameter_names import (
    ParameterSpec,
    accepted_spellings,
    derive_specs,
    name_specs,
)

__all__ = ["MASS_FAMILY", "ParameterSet", "ParameterSpace"]

MASS_FAMILY = "mass"  # in a union: the k_mass of every compliance it selects
_STATICS = ("compliance", "mass")  # the kinds of the joint statics, not of the geometry


@dataclass(frozen=True, eq=False)
class ParameterSpace:
    """Every parameter of one robot, in a fixed order, with the robot's aliases and named sets.

    Built from a :class:`~testbed.robot.robot_model.RobotModel` (``robot.parameters``). Kinds come
    in the order of :data:`KINDS`, so geometric parameters precede compliances in every set; within
    a kind, parameters with an alias come first, in the order of the model's alias table (so a
    KR 270 set's columns come in the paper's order, its alias table's), then the others in chain
    order.

    Attributes:
        source: The model file the space belongs to. Two spaces are equal when their parameters
            are (two copies of one file, say), whatever the files.
        specs: Every parameter, in order.
        prismatic: Shape (n,), whether each joint slides.
        rotation_axes: Shape (n, 2, 3): each joint's two unit axes perpendicular to its axis, in
            its body frame (the axes of its ``rot_*`` parameters).
        named_sets: Name -> parameter names: the generic sets and the model's own.
    """

    source: Path
    specs: tuple[ParameterSpec, ...]
    prismatic: np.ndarray
    rotation_axes: np.ndarray
    named_sets: Mapping[str, tuple[str, ...]]
    _lookup: Mapping[str, int] = field(repr=False)

    @classmethod
    def build(cls, source: Path, joint_axes, prismatic, has_tool: bool,
              aliases: Mapping[str, str] | None = None,
              alias_sets: Mapping[str, Iterable[str]] | None = None,
              targets: tuple[str, ...] = ("smr",)) -> ParameterSpace:
        """Derive the parameters of a chain.

        Args:
            source: The model file.
            joint_axes: Shape (n, 3), each joint's axis in its body frame.
            prismatic: Shape (n,), whether each joint slides.
            has_tool: Whether the SMR's body is a tool body fixed to the last link (then its
                placement has parameters ``tool.*``) rather than the last link itself.
            aliases: The model's own names, alias -> generic name, in the order they are listed.
            alias_sets: The model's named sets, name -> parameter names.
            targets: The tool's target sites, ``smr`` first: each has parameters
                ``<site>.x_mm`` ``<site>.y_mm`` ``<site>.z_mm``.

        Raises:
            ParameterError: an alias names no parameter, a name is used twice, or a named set
                names an unknown parameter.
        """
        prismatic = np.asarray(prismatic, dtype=bool)
        rotation_axes, generic = derive_specs(np.asarray(joint_axes, dtype=float), prismatic,
                                              has_tool, tuple(targets))
        aliases = dict(aliases or {})
        specs = name_specs(generic, aliases)
        lookup = accepted_spellings(specs, aliases)
        space = cls(source, specs, prismatic, rotation_axes, {}, lookup)
        sets = space._generic_sets()
        for name, members in (alias_sets or {}).items():
            if name in sets:
                raise ParameterError(f"the named set '{name}' is already defined; rename it")
            sets[name] = space.parameter_set(list(members)).names
        object.__setattr__(space, "named_sets", sets)
        return space

    def __eq__(self, other) -> bool:
        return isinstance(other, ParameterSpace) and (other is self or (
            other.specs == self.specs and np.array_equal(other.rotation_axes, self.rotation_axes)))

    def __hash__(self) -> int:
        return hash(self.specs)

    @property
    def n_joints(self) -> int:
        return len(self.prismatic)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(spec.name for spec in self.specs)

    @functools.cached_property
    def targets(self) -> tuple[str, ...]:
        """The tool's target sites, ``smr`` first, in the order of their placements n+1 …."""
        n = self.n_joints
        sites = {s.index: s.generic.split(".")[0] for s in self.specs
                 if s.kind == "length" and s.index > n}
        return tuple(sites[i] for i in sorted(sites))

    @property
    def named_geometry(self) -> tuple[str, ...]:
        """The geometric parameters the model file names (its aliases, the KR 270's twelve), or
        the full list ``geometric`` when it names none: what a truth file always lists."""
        named = tuple(s.name for s in self.specs if s.kind not in ("compliance", "mass", "frame")
                      and s.name != s.generic)
        return named or self.named_sets["geometric"]

    def canonical_name(self, name: str) -> str:
        """The printed name of a parameter written any accepted way; raises on an unknown name."""
        name = name.strip()
        if name not in self._lookup:
            raise ParameterError(
                f"unknown parameter '{name}'; valid names are: {', '.join(self.names)}"
            )
        return self.specs[self._lookup[name]].name

    def spec(self, name: str) -> ParameterSpec:
        return self.specs[self._lookup[self.canonical_name(name)]]

    def parameter_set(self, selection: str | Iterable[str] | ParameterSet) -> ParameterSet:
        """Resolve a named set, a ``+``-joined union of named sets and names, or a list of names."""
        if isinstance(selection, ParameterSet):
            if selection.space != self:
                raise ParameterError(
                    f"the parameter set {selection.names} belongs to {selection.space.source}, "
                    f"not to {self.source}"
                )
            return selection
        if isinstance(selection, str):
            parts = [part.strip() for part in selection.split("+")]
            names = [name for part in parts if part != MASS_FAMILY for name in self._expand(part)]
            if MASS_FAMILY in parts:
                names += self._mass_family(names, selection)
        else:
            names = [self.canonical_name(n) for n in selection]
        if len(set(names)) != len(names):
            raise ParameterError(f"parameter set {names} names a parameter twice")
        if not names:
            raise ParameterError("a parameter set needs at least one parameter")
        order = sorted(self._lookup[n] for n in names)
        return ParameterSet(tuple(self.specs[i] for i in order), self)

    def _mass_family(self, names: list[str], selection: str) -> list[str]:
        """The ``k_mass`` of every compliance among ``names``: the family ``mass`` of a union."""
        joints = [spec.index for spec in self.specs if spec.kind == "compliance"
                  and spec.name in names]
        if not joints:
            raise ParameterError(
                f"the parameter set '{selection}' asks for '{MASS_FAMILY}' (the weight's sag "
                f"beyond the nominal masses, at the joints whose compliances are identified) but "
                f"selects no compliance; add compliances (e.g. 'compliances+{MASS_FAMILY}'), or "
                f"name the k_mass parameters themselves")
        return [spec.name for spec in self.specs if spec.kind == "mass" and spec.index in joints]

    def _expand(self, part: str) -> tuple[str, ...]:
        if part in self.named_sets:
            return self.named_sets[part]
        try:
            return (self.canonical_name(part),)
        except ParameterError:
            raise ParameterError(
                f"unknown parameter set '{part}'; named sets are {', '.join(self.named_sets)} "
                f"(join them with '+'), or give parameter names: {', '.join(self.names)}"
            ) from None

    def _generic_sets(self) -> dict[str, tuple[str, ...]]:
        def of(test) -> tuple[str, ...]:
            return tuple(spec.name for spec in self.specs if test(spec))

        n = self.n_joints
        placements = of(lambda s: s.kind == "rotation" or (s.kind == "length" and s.index < n))
        smr = of(lambda s: s.kind == "length" and s.index > n)  # every target site's
        offsets = of(lambda s: s.kind == "offset")
        compliances = of(lambda s: s.kind == "compliance")
        masses = of(lambda s: s.kind == "mass")
        base_frame = of(lambda s: s.kind == "frame")
        geometric = tuple(name for name in self.names if name in {*placements, *smr, *offsets})
        return {"geometric": geometric, "placements": placements, "offsets": offsets,
                "smr": smr, "compliances": compliances, "masses": masses,
                "base_frame": base_frame}


@dataclass(frozen=True)
class ParameterSet:
    """An ordered set of one robot's parameters: the columns of an observation matrix.

    Build one with :meth:`ParameterSpace.parameter_set` (or :func:`parameter_set`), from a named
    set (``"paper9"``), a union (``"paper9+elastostatic5"``) or a list of parameter names.
    """

    specs: tuple[ParameterSpec, ...]
    space: ParameterSpace

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.specs)

    @property
    def units(self) -> tuple[str, ...]:
        return tuple(p.unit for p in self.specs)

    def __len__(self) -> int:
        return len(self.specs)

    def mask(self, kind: str) -> np.ndarray:
        """Boolean mask of the parameters of one kind, shape (p,)."""
        return np.array([p.kind == kind for p in self.specs], dtype=bool)

    @property
    def geometric(self) -> ParameterSet:
        """The parameters of the chain's geometry and the base frame: neither springs nor
        masses."""
        return ParameterSet(tuple(p for p in self.specs if p.kind not in _STATICS), self.space)

    @property
    def geometric_mask(self) -> np.ndarray:
        """Boolean mask of :attr:`geometric`'s parameters, shape (p,)."""
        return np.array([p.kind not in _STATICS for p in self.specs], dtype=bool)

    @property
    def compliances(self) -> ParameterSet:
        return ParameterSet(tuple(p for p in self.specs if p.kind == "compliance"), self.space)

    @property
    def masses(self) -> ParameterSet:
        """The ``k_mass`` parameters: the weight's sag beyond the nominal masses'."""
        return ParameterSet(tuple(p for p in self.specs if p.kind == "mass"), self.space)

    def index(self, name: str) -> int:
        return self.names.index(self.space.canonical_name(name))

    def values(self, mapping: Mapping[str, float]) -> np.ndarray:
        """The vector of this set from a ``{name: value}`` mapping; missing names are zero."""
        canonical = {self.space.canonical_name(k): float(v) for k, v in mapping.items()}
        return np.array([canonical.get(n, 0.0) for n in self.names])

    def as_dict(self, values: np.ndarray) -> dict[str, float]:
        values = np.asarray(values, dtype=float)
        if values.shape != (len(self),):
            raise ParameterError(f"expected {len(self)} values for {self.names}, got {values.shape}")
        return dict(zip(self.names, values.tolist(), strict=True))
