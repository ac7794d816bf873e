"""Parameter sets of a robot and deviations: values of some parameters, as both engines read them.

The parameters themselves, their names and kinds, are derived from the robot's kinematic tree in
:mod:`testbed.robot.parameter_space`; a :class:`ParameterSet` is an ordered selection of them (the
columns of an observation matrix), and a :class:`Deviation` gives them values, split here into what
each part of the chain needs (placement shifts, placement rotations, zero offsets, compliances).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from testbed.errors import ParameterError
from testbed.robot.parameter_names import KINDS, ParameterSpec
from testbed.robot.parameter_space import ParameterSet, ParameterSpace

__all__ = ["KINDS", "Deviation", "ParameterSet", "ParameterSpace", "ParameterSpec", "parameter_set"]

_SLIDE_MM_PER_M = 1000.0  # a slide's zero offset is given in [mm], its joint coordinate is in [m]


def parameter_set(selection: str | Iterable[str] | ParameterSet,
                  space: ParameterSpace | None = None) -> ParameterSet:
    """Resolve a selection in a robot's parameter space; without one, in the default KR 270's."""
    if isinstance(selection, ParameterSet) and space is None:
        return selection
    if space is None:
        from testbed.robot.robot_model import KR270_MJCF, load_robot  # loaded on demand

        space = load_robot(KR270_MJCF).parameters
    return space.parameter_set(selection)


@dataclass(frozen=True)
class Deviation:
    """Values of some parameters: a perturbation of the nominal robot, or an estimate.

    Attributes:
        parameters: Which parameters the values are for.
        values: Shape (..., p), each in its parameter's unit (lengths [mm], angles [rad],
            compliances [rad/(N*m)] or [m/N]). Leading axes batch several deviations (e.g. one
            estimate per Monte-Carlo trial).
    """

    parameters: ParameterSet
    values: np.ndarray

    def __post_init__(self) -> None:
        values = np.asarray(self.values, dtype=float)
        if values.shape[-1:] != (len(self.parameters),):
            raise ParameterError(
                f"a deviation of {self.parameters.names} needs {len(self.parameters)} values in its "
                f"last axis, got shape {values.shape}"
            )
        object.__setattr__(self, "values", values)

    @classmethod
    def zero(cls, selection: str | Iterable[str] | ParameterSet,
             space: ParameterSpace | None = None) -> Deviation:
        params = parameter_set(selection, space)
        return cls(params, np.zeros(len(params)))

    @classmethod
    def from_dict(cls, mapping: Mapping[str, float], space: ParameterSpace | None = None):
        params = parameter_set(list(mapping), space)
        return cls(params, params.values(mapping))

    def as_dict(self) -> dict[str, float]:
        return self.parameters.as_dict(self.values)

    @property
    def n_joints(self) -> int:
        return self.parameters.space.n_joints

    def has(self, kind: str) -> bool:
        """Whether the deviation holds parameters of a kind (see ``KINDS``)."""
        return bool(self.parameters.mask(kind).any())

    def placement_shifts_mm(self) -> np.ndarray:
        """Translation of each placement in its parent body's frame, shape (..., n+1+T, 3), in
        [mm].

        Placements 0 … n-1 are the joints' bodies, n the tool body, n+1 … n+T the T target sites
        (``smr`` first).
        """
        placements = self.n_joints + 1 + len(self.parameters.space.targets)
        return self._gather("length", (placements, 3), lambda spec: (spec.index, spec.axis))

    def placement_rotations_rad(self) -> np.ndarray:
        """Turn of each joint's placement about its two perpendicular axes, shape (..., n, 2)."""
        return self._gather("rotation", (self.n_joints, 2), lambda spec: (spec.index, spec.axis))

    def joint_offsets(self) -> np.ndarray:
        """Zero offset of each joint in its coordinate's unit, shape (..., n): [rad], or [m] for a
        slide (whose offset parameter is in [mm])."""
        offsets = self._gather("offset", (self.n_joints,), lambda spec: (spec.index,))
        slides = self.parameters.space.prismatic
        if slides.any():
            offsets[..., slides] /= _SLIDE_MM_PER_M
        return offsets

    def frame_values(self) -> np.ndarray:
        """The base frame's placement (x, y, z [mm], a, b, c [rad]), shape (..., 6)."""
        return self._gather("frame", (6,), lambda spec: (spec.axis,))

    def compliances(self) -> np.ndarray | None:
        """Compliance of each joint, shape (..., n), or None when the deviation holds none."""
        if not self.has("compliance"):
            return None
        return self._gather("compliance", (self.n_joints,), lambda spec: (spec.index,))

    def _gather(self, kind: str, shape: tuple[int, ...], where) -> np.ndarray:
        out = np.zeros(self.values.shape[:-1] + shape)
        for col, spec in enumerate(self.parameters.specs):
            if spec.kind == kind:
                out[(Ellipsis, *where(spec))] += self.values[..., col]
        return out

