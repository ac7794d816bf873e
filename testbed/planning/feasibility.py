"""Feasible poses for the planners: the constraints of Wu et al. eq. 16 in the nominal model, batched.

Every constraint is written g ≤ 0 so that planners can use the values (and a margin) directly:

- C1 joint limits: ``q - q_max`` and ``q_min - q`` [rad], the model's box; where the model file
  states a controller range (limits in the controller's angles, ``RobotModel.controller``), also
  ``q_c - q_c,max`` and ``q_c,min - q_c`` with ``q_c = C⁻¹ (q - o)``, linear in the model's angles
  (FANUC's J3, ``θ3 - θ2``): the sampler rejects poses outside it, the planners clip to the box
  and keep only poses that meet both;
- C2 load rating: ``|F| - F_max`` [N];
- C3 tool axis within ``max_tool_tilt_deg`` of the downward vertical while loaded (so that a
  hanging mass can pull on the SMR): ``cos(tilt_max) - (-z_tool · e_z)`` (dimensionless); it binds on
  loaded experiments, or on all of them when the scenario requires loads;
- C4 SMR height ``z_min - z`` and distance from the A1 axis ``r_min - r`` [mm], and an optional box.

Every pose must keep the robot's own collision model: its links that are not adjacent, and the
floor, at least the clearance apart (:mod:`testbed.cell.robot_collisions`, the cell's default
clearance of 20 mm), which MuJoCo checks on the nominal model. In a scenario with a cell
(``[cell]``, docs/cell.md), the cell's C5 (no collision: the robot with the cell and with itself,
with the cell's clearance and floor) takes its place, with C6 (the tracker sees the SMR) and C7
(the beam inside the SMR's acceptance) (:mod:`testbed.cell`). :meth:`Feasibility.is_feasible`
asks MuJoCo about the poses that pass C1-C4, so the analytic constraints screen first and MuJoCo
sees only the candidates.

In a cell, C5-C7 are kept for the cell as it will be on the day (docs/cell.md, "Margins"): each
pose is checked where the arm will stand, sagged under its load and weight as the estimator's
model predicts (:mod:`testbed.estimator.joint_deflection`), and kept only where the probability
that the real cell keeps its constraints, from the spreads ``[truth]`` states
(:mod:`testbed.cell.margins`), reaches ``[cell] keep_probability``.

The sampler draws poses a controller takes: its angles rounded to the controller's resolution
(:meth:`~testbed.robot.robot_model.RobotModel.round_to_controller`), and checks them as rounded.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from testbed.cell.margins import CellSpreads
from testbed.errors import PlanningError
from testbed.estimator.arm_weight import ArmWeight
from testbed.estimator.joint_deflection import joint_deflection_rad
from testbed.estimator.serial_chain import SerialChain
from testbed.planning.aiming import aim_wrist
from testbed.planning.infeasibility import why_infeasible
from testbed.robot.robot_model import RobotModel
from testbed.scenario import Constraints
from testbed.scenario.cell_spec import CellSpec
from testbed.scenario.model_spec import ModelSpec
from testbed.scenario.scenario_on_robot import ScenarioOnRobot
from testbed.scenario.tracker import TrackerSpec

_LOAD_EPS_N = 1e-9  # a force below this counts as no load


@dataclass(frozen=True)
class Feasibility:
    """The constraints of one scenario bound to a robot and the estimator's chain.

    Attributes:
        cell: The scenario's MuJoCo cell (C5-C7), or None.
        tracker: The scenario's tracker (where the beam starts, the SMR's acceptance), with a cell.
    """

    robot: RobotModel
    chain: SerialChain
    constraints: Constraints
    loads_required: bool = False
    cell: CellSpec | None = None
    tracker: TrackerSpec | None = None
    model: ModelSpec = ModelSpec(gravity=False)
    spreads: CellSpreads = CellSpreads()

    @classmethod
    def of(cls, scenario: ScenarioOnRobot, chain: SerialChain | None = None,
           constraints: Constraints | None = None) -> Feasibility:
        """The constraints of a scenario on its robot (``constraints``: the scenario's unless
        given), with its cell, the tracker, the model's weight and the ``[truth]`` spreads the
        cell's margins come from."""
        cell = scenario.cell
        return cls(scenario.robot, SerialChain.from_robot(scenario.robot) if chain is None else chain,
                   scenario.constraints if constraints is None else constraints,
                   scenario.loads_required, cell,
                   scenario.tracker if cell else None, scenario.model,
                   CellSpreads.of(scenario.truth, scenario.robot) if cell else CellSpreads())

    @property
    def has_cell(self) -> bool:
        return self.cell is not None

    def cell_feasible(self, q_rad: np.ndarray, force_N: np.ndarray | None = None,
                      needed: int | None = None) -> np.ndarray:
        """Whether each configuration (..., n) keeps C5-C7 with margin in the cell, shape (...);
        all True without a cell: see :meth:`cell_margins`.

        With ``needed``, the margins are computed in the configurations' order only until that
        many are kept, and the configurations after the last of them are marked False unchecked:
        what a sampler that keeps the first ``needed`` asks for (the margins are most of a cell
        check's cost).
        """
        q = np.asarray(q_rad, dtype=float)
        if self.cell is None:
            return np.ones(q.shape[:-1], dtype=bool)
        flat = q.reshape(-1, q.shape[-1])
        if not len(flat):
            return np.ones(q.shape[:-1], dtype=bool)
        force = None if force_N is None else np.broadcast_to(force_N, q.shape[:-1] + (3,)).reshape(-1, 3)
        # The verdicts alone first (CellChecker.feasible, several times quicker than the check
        # with every margin): a pose that fails at the sag cannot keep a margin either.
        standing = flat + self.joint_deflection_rad(flat, force)
        kept = _checker(self.robot, self.cell, self.tracker).feasible(standing)
        candidates = np.flatnonzero(kept)
        kept[:] = False
        start, found = 0, 0
        while start < len(candidates) and (needed is None or found < needed):
            size = len(candidates) if needed is None else max(32, 2 * (needed - found))
            rows = candidates[start : start + size]
            kept[rows] = self.cell_margins(flat[rows], None if force is None else force[rows],
                                           standing_rad=standing[rows]).kept
            found += int(kept[rows].sum())
            start += size
        if needed is not None and found > needed:  # only the first ``needed`` count as checked
            kept[candidates[np.cumsum(kept[candidates]) > needed]] = False
        return kept.reshape(q.shape[:-1])

    def cell_margins(self, q_rad: np.ndarray, force_N: np.ndarray | None = None,
                     every_pose: bool = False, standing_rad: np.ndarray | None = None):
        """C5-C7 at configurations (N, n) [rad] under forces (N, 3) [N] (None: unloaded), as the
        arm will stand, sagged as the model predicts (:func:`joint_deflection_rad`), with the
        margins and probabilities of :class:`~testbed.cell.margin_check.MarginCheck` against the
        scenario's stated spreads. The standard deviations are computed for the poses that keep
        C5-C7 at the sag (those a planner may keep), or for all with ``every_pose`` (a report);
        where they are not, they are 0 and the probability of a failing constraint 0.
        ``standing_rad``: the sagged configurations where the caller has them already."""
        from testbed.cell.cell_check import CellCheck
        from testbed.cell.margin_check import MarginCheck

        q = np.asarray(q_rad, dtype=float)
        standing = (q + self.joint_deflection_rad(q, force_N) if standing_rad is None
                    else np.asarray(standing_rad, dtype=float))
        check = _checker(self.robot, self.cell, self.tracker).check(standing)
        std = np.zeros((4, len(q)))
        ok = np.ones(len(q), dtype=bool) if every_pose else check.feasible
        if ok.any():
            part = _margins(self.robot, self.cell, self.tracker, self.spreads).evaluate(
                standing[ok], CellCheck.rows(check, ok), self.cell.keep_probability)
            std[:, ok] = (part.collision_std_mm, part.sight_std_mm, part.acceptance_std_deg,
                          part.elevation_std_deg)
        return MarginCheck(check, *std, self.cell.keep_probability)

    def joint_deflection_rad(self, q_rad: np.ndarray, force_N: np.ndarray | None = None):
        """The joints' deflection the model predicts under the forces (..., 3) [N] and, with the
        scenario's ``[model] gravity``, the arm's weight, shape (..., n), in [rad]."""
        return joint_deflection_rad(self.chain, self.robot.compliance_rad_per_Nm, q_rad, force_N,
                                    _weight(self.robot, self.model))

    def collision_free(self, q_rad: np.ndarray) -> np.ndarray:
        """Whether each configuration (..., n) keeps the robot's collision model (self-collision
        and the floor, :mod:`testbed.cell.robot_collisions`), shape (...)."""
        q = np.asarray(q_rad, dtype=float)
        flat = q.reshape(-1, q.shape[-1])
        if not len(flat):
            return np.ones(q.shape[:-1], dtype=bool)
        from testbed.cell.robot_collisions import RobotCollisions

        return RobotCollisions.cached(self.robot).collision_free(flat).reshape(q.shape[:-1])

    def constraint_values(self, q_rad: np.ndarray, force_N: np.ndarray | None = None):
        """All constraint values g (feasible where every g ≤ 0), shape (..., n_g).

        Args:
            q_rad: Commanded configurations, shape (..., n), in [rad] ([m] for a slide).
            force_N: Forces on the SMR point, shape (..., 3), in [N]; None means unloaded.
        """
        q = np.asarray(q_rad, dtype=float)
        pose = self.chain.forward(q)
        smr = pose.point("smr")
        c = self.constraints
        parts = [q - self.robot.upper_rad, self.robot.lower_rad - q]
        if self.robot.controller is not None:
            parts.append(self.robot.controller.limit_values(q))
        parts.append((c.min_smr_height_mm - smr[..., 2])[..., None])
        parts.append((c.min_smr_radius_mm - np.hypot(smr[..., 0], smr[..., 1]))[..., None])
        if c.workspace_box_mm is not None:
            lo, hi = (np.asarray(b, dtype=float) for b in c.workspace_box_mm)
            parts += [smr - hi, lo - smr]
        magnitude = np.zeros(q.shape[:-1])
        if force_N is not None:
            magnitude = np.broadcast_to(np.linalg.norm(force_N, axis=-1), q.shape[:-1])
        parts.append((magnitude - c.max_force_N)[..., None])
        downward = -pose.tool_rotation[..., 2, 2]  # cosine of the tool axis' angle to -e_z
        tilt = np.cos(np.deg2rad(c.max_tool_tilt_deg)) - downward
        binds = np.ones_like(magnitude, dtype=bool) if self.loads_required else magnitude > _LOAD_EPS_N
        parts.append(np.where(binds, tilt, -1.0)[..., None])
        if self.cell is not None:
            parts.append(self._acceptance_values(pose, smr))
        return np.concatenate(parts, axis=-1)

    def _acceptance_values(self, pose, smr: np.ndarray) -> np.ndarray:
        """C7 in the chain, as cosines: cos(half-angle) − cos(incidence) and, with an elevation
        range, its two ends against the beam's elevation (sines), shape (..., 1 or 3).

        MuJoCo checks C7 too; this screen, from the same nominal geometry, spares it the ~93 % of
        random poses whose SMR faces away (a 30° cone is 7 % of the sphere)."""
        tracker = self.tracker
        beam = tracker.head_mm - smr
        beam = beam / np.linalg.norm(beam, axis=-1, keepdims=True)
        opening = pose.tool_rotation @ np.asarray(tracker.smr_axis)
        cos_half = np.cos(np.deg2rad(tracker.acceptance_half_angle_deg))
        parts = [(cos_half - np.sum(opening * beam, axis=-1))[..., None]]
        if tracker.elevation_range_deg:
            low, high = np.sin(np.deg2rad(tracker.elevation_range_deg))
            up = -(beam @ tracker.rotation)[..., 2]  # the beam from the head, in tracker axes
            parts.append(np.stack([low - up, up - high], axis=-1))
        return np.concatenate(parts, axis=-1)

    def is_feasible(self, q_rad: np.ndarray, force_N: np.ndarray | None = None, tol: float = 0.0,
                    needed: int | None = None):
        """Whether each experiment satisfies every constraint, shape (...): C1-C4, then the
        robot's collision model, or C5-C7 with a cell (with ``needed``, only the first ``needed``
        that keep them are marked: :meth:`cell_feasible`)."""
        ok = np.all(self.constraint_values(q_rad, force_N) <= tol, axis=-1)
        if np.any(ok):
            q = np.broadcast_to(np.asarray(q_rad, dtype=float), ok.shape + (self.robot.n_joints,))
            ok = ok.copy()
            if self.cell is None:
                ok[ok] = self.collision_free(q[ok])
            else:
                force = None if force_N is None else np.broadcast_to(force_N, ok.shape + (3,))[ok]
                ok[ok] = self.cell_feasible(q[ok], force, needed)
        return ok

    def sample_configurations(self, rng: np.random.Generator, n: int, loaded: bool = False,
                              max_draws: int = 2_000_000) -> np.ndarray:
        """``n`` feasible configurations drawn uniformly (by rejection) and rounded to the
        controller's resolution, shape (n, n_joints), in [rad].

        In a cell, the wrist's last joints are drawn in the windows where the tool hangs (loaded)
        and the SMR faces the tracker (:func:`~testbed.planning.aiming.aim_wrist`), the others
        uniformly.

        Args:
            loaded: Sample configurations where C3 binds (tool axis near the downward vertical).

        Raises:
            PlanningError: the constraints admit (almost) no configuration.
        """
        force = None
        if loaded or self.loads_required:  # a probe load, 1 N or C2's limit if lower, makes C3 bind
            force = np.array([0.0, 0.0, -min(1.0, self.constraints.max_force_N)])
        out, drawn = [], 0
        batch = max(4096, 2 * n)
        q = np.empty((0, self.robot.n_joints))  # the last batch drawn, which a refusal explains
        while sum(len(o) for o in out) < n:
            if drawn >= max_draws:
                raise PlanningError(
                    f"only {sum(len(o) for o in out)} of {n} feasible configurations in {drawn} "
                    f"random draws: the constraints admit almost no pose; "
                    f"{why_infeasible(self, q, force)}"
                )
            q = self.robot.random_configurations(rng, batch)
            if self.cell is not None:  # the wrist turned to face the right way (planning.aiming)
                tilt = self.constraints.max_tool_tilt_deg if force is not None else None
                q = aim_wrist(self.chain, q, self.tracker, tilt,
                              (self.robot.lower_rad, self.robot.upper_rad), rng)
            q = self.robot.round_to_controller(q)
            drawn += batch
            out.append(q[self.is_feasible(q, force, needed=n - sum(len(o) for o in out))])
        return np.concatenate(out)[:n]


def _checker(robot: RobotModel, cell: CellSpec, tracker: TrackerSpec):
    """One single-threaded checker per robot file and cell in each process (planner workers
    build their own: a checker holds MuJoCo data, which is not sent between processes). Keyed by
    the file, since every task a worker receives brings its own unpickled copy of the robot."""
    return _checker_of_file(robot.mjcf_path, cell, tracker)


@functools.lru_cache(maxsize=8)
def _checker_of_file(path, cell: CellSpec, tracker: TrackerSpec):
    from testbed.cell import CellChecker, CellModel
    from testbed.robot.robot_model import load_robot

    return CellChecker(CellModel.cached(load_robot(path), cell, tracker))


def _margins(robot: RobotModel, cell: CellSpec, tracker: TrackerSpec, spreads: CellSpreads):
    """One margin computation per robot file, cell and spreads in each process (it holds MuJoCo
    data and the robot's shifted copies, compiled once), keyed by the file as the checker is."""
    return _margins_of_file(robot.mjcf_path, cell, tracker, spreads)


@functools.lru_cache(maxsize=8)
def _margins_of_file(path, cell: CellSpec, tracker: TrackerSpec, spreads: CellSpreads):
    from testbed.cell import CellMargins, CellModel
    from testbed.robot.robot_model import load_robot

    return CellMargins(CellModel.cached(load_robot(path), cell, tracker), spreads)


def _weight(robot: RobotModel, model: ModelSpec) -> ArmWeight | None:
    return _weight_of_file(robot.mjcf_path, model)


@functools.lru_cache(maxsize=8)
def _weight_of_file(path, model: ModelSpec) -> ArmWeight | None:
    from testbed.robot.robot_model import load_robot

    return ArmWeight.of(model, load_robot(path))
