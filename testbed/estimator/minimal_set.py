"""The minimal identifiable set of a robot's parameters: the robot's parameters meet the algorithm.

A thin layer between a robot's parameter space (:mod:`testbed.robot.parameter_space`, derived from
its model file) and the robot-independent
:func:`~testbed.estimator.base_parameters.find_base_parameters`: it draws random poses, builds their
identification Jacobians with the estimator's nominal model (analytic, :mod:`estimator_model`), puts
the columns in the order of preference and passes names, units and numbers on.

:func:`identifiable_set` is what a scenario identifies on a robot that names no set of its own
(docs/scenarios.md, "Any robot"): position-only measurement, the base frame and the SMR known.

A set found on random poses can still be more than some measurements see (axis sweeps that never
turn a joint): :func:`seen_at_poses` checks it on the measured poses themselves, with the same
rank tolerance (a column that adds less than 1/√``MAX_CONDITION`` of new motion, scaled, is not
seen), and :func:`unseen_at_poses_message` names what they cannot see and the poses that would.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

from testbed.errors import IdentifiabilityError, InputError
from testbed.estimator.arm_weight import ArmWeight
from testbed.estimator.base_parameters import BaseParameters, find_base_parameters
from testbed.estimator.estimator_model import EstimatorModel
from testbed.estimator.information import MAX_CONDITION
from testbed.pose_set import PoseSet
from testbed.robot.parameters import ParameterSet, ParameterSpec
from testbed.robot.robot_model import RobotModel
from testbed.robot.wrench import Wrench

FULL_LIST = "geometric+compliances"  # every joint placement, zero offset, the SMR, every compliance
# What a scenario may identify with the base and the SMR known: the joints' placements (the tool's
# placement in the last link moves the SMR as the SMR's own does, so it is known with it).
_KNOWN_FREE = "placements+offsets"
SET_POSES = 200  # random poses of identifiable_set: a few times the parameters of a 7R arm
SET_SEED = 12  # its seed, fixed: the set of a robot file is one answer, not a draw
# Preference of the base columns: engineers calibrate zero offsets and link lengths; the redundant
# rotations and SMR coordinates merge into them (base_parameters, "Which columns"). The base frame's
# placement comes before the joints' turns: at nominal (rigid) the registration's tilt and the first
# joint's placement turn move the targets alike, but under the arm's weight only the joint's tilts
# the arm against gravity, so the sag tells them apart by k·tilt. The registration's, which every
# tracker has (0.5° in docs/cell.md), is kept: with the joint's kept instead, a 0.5° registration
# error would leave 0.04-0.09 mm unmodelled on the four arms of assets/ (tests/test_exact_recovery.py).
# A k_mass (the weight's sag beyond the nominal masses) comes last: where the data cannot tell it
# from a compliance, the compliance is kept and the masses are held nominal.
_PREFERENCE = {"offset": 0, "length": 1, "frame": 1.5, "rotation": 2, "compliance": 4, "mass": 5}
_AXIS = "xyz"
_STILL_DEG = 1.0  # a joint whose measured values span less has not moved, for the fix's advice
_SETS: dict[tuple, MinimalSet] = {}  # minimal_of's answers by robot file hash and selection


def random_experiments(robot: RobotModel, n: int, rng: np.random.Generator,
                       max_force_N: float = 0.0) -> PoseSet:
    """``n`` configurations uniform within the joint limits, loaded when ``max_force_N`` > 0.

    A loaded pose carries a vertical force pulling down on the SMR, uniform in [0, max_force_N]
    (the scenarios' loads, docs/scenarios.md); the work cell's constraints are ignored, since the
    question is what the model can identify at all, not what one plan does.
    """
    if n < 1:
        raise InputError(f"the minimal set needs at least one pose, got {n}")
    q = robot.random_configurations(rng, n)
    if max_force_N <= 0:
        return PoseSet.unloaded(q)
    return PoseSet(q, Wrench.vertical(-rng.uniform(0.0, max_force_N, n)))


def preferred_order(params: ParameterSet) -> ParameterSet:
    """The set's parameters in the order of preference: zero offsets, placement translations,
    the base frame's placement, placement rotations, the SMR's coordinates, compliances, each in
    chain order."""
    n = params.space.n_joints

    def rank(spec: ParameterSpec):
        smr = spec.kind == "length" and spec.index > n  # a target site's
        return 3 if smr else _PREFERENCE[spec.kind], spec.index, spec.axis

    return ParameterSet(tuple(sorted(params.specs, key=rank)), params.space)


def minimal_set(experiments: PoseSet, parameters: str | ParameterSet,
                robot: RobotModel, weight: ArmWeight | None = None) -> BaseParameters:
    """The base parameters of a parameter set over some experiments.

    The columns are taken in :func:`preferred_order`: an earlier parameter stays independent, a
    later one merges into it. With the arm's ``weight`` in the model a compliance's column holds
    the sag under the weight too (v_j τ_w,j), so unloaded experiments see the compliances of the
    joints the weight turns.
    """
    params = preferred_order(robot.parameter_set(parameters))
    model = EstimatorModel.nominal(params, robot, weight=weight)
    _, stack = model.predict_with_jacobian(np.zeros(len(params)), experiments.q_rad,
                                           experiments.wrench, experiments.target)
    columns = [model.parameters.index(name) for name in params.names]  # the model's own order
    return find_base_parameters(stack[..., columns], params.names, params.units)


def seen_at_poses(weighted_b: np.ndarray, params: ParameterSet,
                  max_condition: float = MAX_CONDITION) -> BaseParameters:
    """The base parameters of ``params`` over measured poses, their columns in
    :func:`preferred_order` (so a parameter the data cannot tell from earlier ones is the one
    dropped, as in the structural merges).

    Args:
        weighted_b: W B of the measurements at nominal (B where every coordinate weighs alike),
            shape (m, 3, p), its columns in the order of ``params``.
        params: The parameters of the columns.
        max_condition: The identification's limit on cond(D M D): a column adding less than
            1/√max_condition of new motion (unit columns) is not seen.
    """
    ordered = preferred_order(params)
    columns = [params.index(name) for name in ordered.names]
    return find_base_parameters(np.asarray(weighted_b)[..., columns], ordered.names, ordered.units,
                                tolerance=1.0 / np.sqrt(max_condition))


def unseen_at_poses_message(seen: BaseParameters, robot: RobotModel, q_rad: np.ndarray) -> str:
    """What measurements at ``q_rad`` (m, n) cannot see (``seen`` from :func:`seen_at_poses`),
    the joints they leave still, and the fix: poses that move them, or the merge."""
    lines = "; ".join(seen.merge(name) for name in seen.dropped_names)
    span = np.rad2deg(np.ptp(np.asarray(q_rad, dtype=float), axis=0))
    still = [f"{robot.joint_names[j]} ({span[j]:.2g} deg)" for j in np.flatnonzero(span < _STILL_DEG)]
    moves = (f"the joints {', '.join(still)} hardly move in them: measure poses that move them (a "
             f"sweep of each)" if still else "measure more poses, spread through every joint's "
             "range (and loads or the arm's weight that turn the joints of a compliance)")
    kept = ", ".join(seen.merged_into) or "the others"
    dropped = ", ".join(seen.dropped_names)
    return (f"the plan of {len(q_rad)} measurements does not see {dropped}. At its poses {lines} "
            f"(rank {seen.rank} of {len(seen.names)} at tolerance {seen.tolerance:.0e} of the "
            f"scaled columns). Either {moves}, or drop them from the parameter set, or identify "
            f"what they see with the merge (unseen='merge', --merge-unseen), which holds "
            f"{dropped} at nominal and says what {kept} then stand for")


def identifiable_set(robot: RobotModel, geometric: bool, compliances: bool,
                     max_force_N: float = 0.0, frames: bool = False,
                     weight: ArmWeight | None = None) -> ParameterSet:
    """The minimal set of a scenario's intent on a robot, position-only.

    Geometric: the base parameters of every joint placement and zero offset (``placements`` +
    ``offsets``), with the base frame and the SMR known; ``frames``: with the base frame's
    placement (``base_frame``) and the SMR (``smr``) unknown too, as a tracker in its own frame
    sees them. Compliances: those of ``compliances`` that vertical loads up to ``max_force_N`` or
    the arm's ``weight`` (a gravity model's, :meth:`ArmWeight.of`) show, found jointly with the
    geometric ones when both are asked for. Found over
    ``SET_POSES`` random poses of seed ``SET_SEED`` and kept per robot file contents (hash), so a
    robot's set is the same in every command.

    Raises:
        InputError: nothing asked for, or compliances with neither loads nor weight.
        IdentifiabilityError: the rank has no clear gap over the poses (the note says why).
    """
    if not (geometric or compliances):
        raise InputError("an identifiable set needs geometric parameters, compliances or both")
    if compliances and max_force_N <= 0 and weight is None:
        raise InputError("compliances are identifiable only under loads or the arm's weight; "
                         "give max_force_N > 0, or a model with gravity")
    selection = candidates(geometric, compliances, frames)
    return minimal_of(robot, robot.parameter_set(selection), max_force_N, weight).identifiable


def candidates(geometric: bool, compliances: bool, frames: bool, masses: bool = False) -> str:
    """The selection :func:`identifiable_set` reduces for a scenario's intent; ``masses`` adds
    the ``k_mass`` of its compliances (the family ``mass``)."""
    return "+".join([_KNOWN_FREE] * geometric + ["smr+base_frame"] * frames
                    + ["compliances"] * compliances + ["mass"] * (masses and compliances))


def minimal_of(robot: RobotModel, params: ParameterSet, max_force_N: float = 0.0,
               weight: ArmWeight | None = None) -> MinimalSet:
    """The minimal identifiable set of ``params`` on a robot and what merged, position-only.

    Over ``SET_POSES`` random poses of seed ``SET_SEED``, each measuring every target of the tool,
    loaded up to ``max_force_N`` when the set holds compliances, with the arm's ``weight`` in the
    model when given (the compliances it shows unloaded stay, the others are named unseen or
    merged); kept per robot file contents (hash), selection, force and weight.

    Raises:
        IdentifiabilityError: the rank has no clear gap over the poses (the note says why).
    """
    compliances = params.mask("compliance").any()
    force = float(max_force_N) if compliances else 0.0
    weight = weight if compliances else None  # the weight shows in the compliance columns alone
    key = (hashlib.sha256(robot.mjcf_path.read_bytes()).hexdigest(), params.names, force,
           _weight_key(weight))
    if key not in _SETS:
        rng = np.random.default_rng(SET_SEED)
        # every pose measures each of the tool's targets: their rows see the shared chain together
        experiments = random_experiments(robot, SET_POSES, rng, force).each_target(
            range(len(robot.targets)))
        result = minimal_set(experiments, params, robot, weight)
        if not result.clear_gap:
            raise IdentifiabilityError(f"{robot.mjcf_path.name}: {result.gap_note}")
        kept = robot.parameter_set([result.names[i] for i in result.base])
        _SETS[key] = MinimalSet(kept, result)
    return _SETS[key]


def _weight_key(weight: ArmWeight | None) -> tuple:
    """What of a weight the minimal set depends on (the links' masses are the file's)."""
    if weight is None:
        return ()
    tool, law = weight.gravity.tool, weight.compensator
    return (tuple(weight.gravity.gravity_m_per_s2.tolist()),
            None if tool is None else (tool.mass_kg, tool.position_mm), law)


@dataclass(frozen=True)
class MinimalSet:
    """A parameter selection reduced to what position measurements identify.

    Attributes:
        identifiable: The base parameters, in the robot space's order.
        factorisation: The rank-revealing factorisation's result (merges, unseen columns).
    """

    identifiable: ParameterSet
    factorisation: BaseParameters

    @property
    def merges(self) -> tuple[str, ...]:
        """One line per dropped parameter that merged into others (``"base.z_mm merges into
        d1"``); the unseen ones are not merges."""
        result = self.factorisation
        return tuple(result.merge(result.names[i]) for i in result.dropped
                     if i not in result.unseen)

    @property
    def combinations(self) -> dict[str, str]:
        """What each base parameter that absorbed others stands for, by name
        (``{"d1": "d1 + base.z_mm"}``)."""
        return {name: self.factorisation.combination(name)
                for name in self.factorisation.merged_into}


def what_it_moves(spec: ParameterSpec, robot: RobotModel) -> str:
    """One line on what a parameter changes in the robot, e.g. ``"x of link_3 in link_2"``."""
    n = robot.n_joints
    if spec.kind == "length":
        if spec.index > n:
            return f"{_AXIS[spec.axis]} of the {robot.targets[spec.index - n - 1]} site in {robot.tool_body}"
        if spec.index == n:
            return f"{_AXIS[spec.axis]} of {robot.tool_body} in {robot.tool_parent_body}"
        return (f"{_AXIS[spec.axis]} of {robot.body_names[spec.index]}'s origin in "
                f"{robot.parent_body_names[spec.index]}")
    if spec.kind == "frame":
        what = f"{_AXIS[spec.axis]} of" if spec.axis < 3 else f"turn about the {_AXIS[spec.axis - 3]} axis of"
        return f"{what} the base frame in its nominal place (docs/cell.md, tracker frame)"
    joint = robot.joint_names[spec.index]
    if spec.kind == "rotation":
        axis = spec.generic.rsplit("rot_", 1)[1].split("_")[0]
        return (f"turn of {robot.body_names[spec.index]} about its {axis} axis at {joint}'s anchor "
                f"(perpendicular to the joint)")
    if spec.kind == "offset":
        return f"zero offset of joint {joint} (true value = commanded + offset)"
    if spec.kind == "mass":
        return (f"joint {joint}'s sag under the links' and tool's weight beyond its compliance "
                f"times the nominal gravity torque (compliance times the masses' error)")
    return f"compliance of joint {joint}'s spring (deflection per joint torque)"
