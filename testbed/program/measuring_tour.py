"""A plan as a measuring tour: its poses in the order that shortens the measuring time, from
``home`` back to ``home``, every move checked in the work cell, and the time the tour takes.

The order is that of the shortest closed tour (:mod:`testbed.program.tour`) over the plan's
distinct configurations, the cost of a move its synchronous PTP time
(:mod:`testbed.program.travel_time`); a configuration the plan repeats (Wu et al.'s repetitions,
or the same pose under several loads) is measured once after the other, in the plan's order.
Every pose is first checked against C5-C7 (a plan whose poses the cell forbids is refused, as the
``check`` command refuses it), ``home`` against C5; every move between them is then checked along
its path, with via points where a straight move is not free (:mod:`testbed.program.transitions`).

The measuring time is the moves' PTP times at the program's velocity plus, per measured pose,
the settling time and the tracker's reading time; hanging the loads is the operator's and is
counted, not timed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from testbed.cell import CellChecker, CellModel
from testbed.errors import InputError, ModelFileError
from testbed.pose_set import PoseSet
from testbed.program.program_settings import ProgramSettings
from testbed.program.tour import Tour, shortest_tour
from testbed.program.transitions import Transition, TransitionPlanner
from testbed.program.travel_time import axis_speeds_rad_s, ptp_time_matrix_s

_HOME_KEY = "home"
_LOAD_TOLERANCE = 1e-9  # two wrenches closer than this, in [N] and [N*m], are the same load


@dataclass(frozen=True, eq=False)  # holds arrays
class Step:
    """One point of the program, in the order it is visited.

    Attributes:
        kind: ``"home"``, ``"pose"`` (a measurement) or ``"via"``.
        q_rad: The configuration, shape (n,), model angles in [rad] ([m]).
        plan_row: The plan's row measured here (from 1); 0 for home and via points.
        load: The wrench hung at a pose, (fx, fy, fz, mx, my, mz) in [N] and [N*m]; zeros at home
            and via points (what hangs then is the last pose's load).
        change_load: Whether the operator must change the load before the reading: it differs
            from the one hanging (at the final home: a load still hangs and comes off).
        move_s: The time of the move that reaches this point, in [s].
    """

    kind: str
    q_rad: np.ndarray
    plan_row: int
    load: np.ndarray
    change_load: bool
    move_s: float


@dataclass(frozen=True, eq=False)  # holds arrays
class MeasuringTour:
    """A plan's poses as a checked tour.

    Attributes:
        steps: Home, then the poses and via points in order, then home.
        tour: The order of the distinct configurations (exact or heuristic, with its lower bound),
            by straight-move PTP time.
        transitions: The way between each two consecutive distinct configurations.
        settings: The program's settings.
    """

    steps: tuple[Step, ...]
    tour: Tour
    transitions: tuple[Transition, ...]
    settings: ProgramSettings

    @property
    def plan_rows(self) -> np.ndarray:
        """The plan's rows (from 1) in the order they are measured."""
        return np.array([s.plan_row for s in self.steps if s.kind == "pose"])

    @property
    def via_count(self) -> int:
        return sum(s.kind == "via" for s in self.steps)

    @property
    def load_changes(self) -> int:
        return sum(s.change_load for s in self.steps)

    @property
    def move_time_s(self) -> float:
        """The moves' PTP time, via points included, in [s]."""
        return float(sum(s.move_s for s in self.steps))

    @property
    def wait_time_s(self) -> float:
        """Settling and reading at every measured pose, in [s]."""
        return len(self.plan_rows) * (self.settings.settle_s + self.settings.measure_s)

    @property
    def total_time_s(self) -> float:
        """The measuring time without the operator's load changes, in [s]."""
        return self.move_time_s + self.wait_time_s

    def summary(self) -> str:
        """One paragraph: order, time, bound, via points, load changes."""
        s = self.settings
        return (f"tour of {len(self.plan_rows)} poses ({len(self.tour.order)} distinct) from home "
                f"to home: {self.tour.method}; straight-move PTP time {self.tour.cost:.1f} s at "
                f"{s.velocity_percent:g} % speed (lower bound {self.tour.lower_bound:.1f} s), "
                f"{self.via_count} via point(s), moves {self.move_time_s:.1f} s + "
                f"{len(self.plan_rows)} x ({s.settle_s:g} s settling + {s.measure_s:g} s reading) "
                f"= {self.total_time_s:.1f} s measuring time; {self.load_changes} load change(s) "
                f"by the operator, not timed")


def tour_cell(scenario) -> CellModel:
    """The cell a scenario's tour is checked in: its work cell, or without one the robot alone on
    its floor (no tracker head or tripod), whose collisions (the links, the floor) any cell has;
    a tour there keeps no beam (``plan_tour(..., beam=False)``)."""
    from testbed.scenario.cell_spec import CellSpec

    if scenario.cell is not None:
        return CellModel.of(scenario.robot, scenario)
    robot_only = CellSpec(tracker_head_radius_mm=0.0, tripod_radius_mm=0.0)
    return CellModel.cached(scenario.robot, robot_only, scenario.tracker)


def plan_tour(plan: PoseSet, cell: CellModel, settings: ProgramSettings | None = None,
              beam: bool = True) -> MeasuringTour:
    """The measuring tour of a plan in a cell.

    Args:
        plan: The poses to measure.
        cell: The cell the poses and moves are checked in.
        settings: Speed, waits, sampling; the defaults of :class:`ProgramSettings`.
        beam: Whether the poses must keep the tracker's beam (C6, C7) as well as clear of
            collisions (C5); False for a plan made without a cell, whose moves are checked against
            the floor and the robot itself only.

    Raises:
        ModelFileError: the robot's file has no ``home`` keyframe or states no axis speeds.
        InputError: a pose the cell forbids, a ``home`` pose in collision, or a move no via
            point frees.
    """
    settings = ProgramSettings() if settings is None else settings
    robot = cell.robot
    if _HOME_KEY not in robot.keyframes:
        raise ModelFileError(f"{robot.mjcf_path} has no '{_HOME_KEY}' keyframe, where the tour "
                             f"starts and ends; add <key name=\"{_HOME_KEY}\" qpos=\"…\"/>")
    home = robot.keyframes[_HOME_KEY][: robot.n_joints]
    speeds = axis_speeds_rad_s(robot, settings.velocity_percent)
    with CellChecker(cell) as checker:
        _check_poses(checker, plan.q_rad, home, beam)
        distinct, first_row, group = np.unique(plan.q_rad, axis=0, return_index=True,
                                               return_inverse=True)
        by_first = np.argsort(first_row)  # nodes numbered by first appearance in the plan
        distinct, group = distinct[by_first], np.argsort(by_first)[group.ravel()]
        nodes = np.vstack([home, distinct])
        tour = shortest_tour(ptp_time_matrix_s(robot, nodes, speeds))
        planner = TransitionPlanner(checker, robot, home, speeds, settings)
        return _assemble(plan, nodes, group, tour, planner, settings)


def _check_poses(checker: CellChecker, q_rad: np.ndarray, home: np.ndarray, beam: bool) -> None:
    poses = checker.check(q_rad)
    forbidden = np.flatnonzero(~(poses.feasible if beam else poses.collision_free))
    if forbidden.size:
        refusals = (poses.refusal(i) if beam else f"pose {i + 1}: {poses.failures(i)[0]}"
                    for i in forbidden)  # without the beam, C5's sentence comes first
        raise InputError("the cell forbids poses of the plan (row numbers as in the plan): "
                         + "; ".join(refusals).replace("pose ", "row ")
                         + "; run python -m testbed check on the plan, and plan again in the cell")
    at_home = checker.check(home[None])
    if not at_home.collision_free[0]:
        raise InputError(f"the '{_HOME_KEY}' pose collides in the cell: {at_home.failures(0)[0]}; "
                         f"move the cell's obstacles or the model file's home keyframe")


def _assemble(plan: PoseSet, nodes: np.ndarray, group: np.ndarray, tour: Tour,
              planner: TransitionPlanner, settings: ProgramSettings) -> MeasuringTour:
    loads = plan.wrench.as_array
    zero = np.zeros(loads.shape[1])
    steps = [Step("home", nodes[0], 0, zero, False, 0.0)]
    transitions = []
    hanging, here = zero, 0
    for node in [*tour.order, 0]:
        beam = bool(settings.keep_beam and here != 0 and node != 0)  # home need not be in sight
        transition = planner.transition(nodes[here], nodes[node], _move_name(here, node, group),
                                        beam)
        transitions.append(transition)
        for via, move in zip(transition.via_rad, transition.moves[:-1], strict=False):
            steps.append(Step("via", via, 0, zero, False, move.time_s))
        arrival = transition.moves[-1].time_s
        if node == 0:
            steps.append(Step("home", nodes[0], 0, zero, bool(np.any(hanging != 0)), arrival))
            break
        for row in np.flatnonzero(group == node - 1):
            change = not np.allclose(loads[row], hanging, rtol=0, atol=_LOAD_TOLERANCE)
            steps.append(Step("pose", nodes[node], int(row) + 1, loads[row], change, arrival))
            hanging, arrival = loads[row], 0.0
        here = node
    return MeasuringTour(tuple(steps), tour, tuple(transitions), settings)


def _move_name(here: int, there: int, group: np.ndarray) -> str:
    def name(node: int) -> str:
        if node == 0:
            return _HOME_KEY
        rows = np.flatnonzero(group == node - 1) + 1
        return f"the pose of plan row{'s' if len(rows) > 1 else ''} " + ", ".join(map(str, rows))
    return f"from {name(here)} to {name(there)}"
