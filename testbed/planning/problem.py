"""A planning problem: which experiments to choose, under which constraints, judged how.

The problem is the single description every planner receives. It is validated when it is built, so
that a planner never starts work on a problem it cannot solve: too few experiments to identify the
parameter set, constraints that admit no pose, an unknown criterion, a test pose outside the joint
limits or under a force above C2, a test pose whose error no identified parameter moves (ρ0 = 0
for every plan), a work cell that forbids the loads the scenario needs.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from testbed.errors import PlanningError
from testbed.estimator.serial_chain import SerialChain
from testbed.planning.feasibility import Feasibility
from testbed.robot.parameters import ParameterSet
from testbed.robot.robot_model import RobotModel
from testbed.robot.wrench import Wrench
from testbed.scenario import Constraints
from testbed.scenario.consistency import TEST_KEYS, check_loads_allowed, check_test_conditions
from testbed.scenario.scenario_on_robot import ScenarioOnRobot
from testbed.setting_values import refuse

LOAD_DIRECTION = np.array([0.0, 0.0, -1.0])  # loads pull the SMR straight down (docs/scenarios.md)
_FEASIBILITY_PROBE = 64  # poses drawn at construction to prove the constraints admit some
_FEASIBILITY_DRAWS = 400_000
_JOINT_MARGIN_RAD = 1e-9  # planners stay this far inside the limits: a plan survives its CSV round trip


@dataclass(frozen=True, eq=False)  # holds arrays: compare fields, not objects
class PlanningProblem:
    """m experiments to choose for a scenario on a robot.

    Attributes:
        scenario: The calibration scenario resolved on the robot (parameters, loads, test pose,
            noise, constraints; :func:`testbed.resolution.resolve`).
        m: Number of experiments (distinct measurements) of a plan.
        criterion: ``"rho0"`` (Wu et al. eq. 14) or a name of the criteria registry.
        test_q_rad: Test poses, shape (t, n_joints), in [rad]; None takes the scenario's q0 on
            the robot.
        test_force_N: Forces at the test poses, shape (t, 3), in [N]; None takes the scenario's w0
            on the robot (scaled to its rating).
        constraints: Work-cell constraints; None takes the scenario's on the robot (scaled to its
            reach and rating).
        min_force_N: Smallest load of a loaded experiment, in [N] (loaded scenarios only).
        targets: The target sites every experiment measures, each in turn (a plan's rows are
            its poses times these); None takes every target of the robot's tool (its
            ``targets``: ``smr`` alone on a tool with one).
        test_target: The target whose error at the test pose(s) ρ0 predicts; None takes the
            first of ``targets``.
    """

    scenario: ScenarioOnRobot
    m: int
    criterion: str = "rho0"
    test_q_rad: np.ndarray | None = None
    test_force_N: np.ndarray | None = None
    constraints: Constraints | None = None
    min_force_N: float = 0.0
    targets: tuple[str, ...] | None = None
    test_target: str | None = None

    def __post_init__(self) -> None:
        scenario = self.scenario
        if not isinstance(scenario, ScenarioOnRobot):
            raise PlanningError(f"a planning problem takes a scenario resolved on its robot, got "
                                f"{scenario!r}; pass testbed.resolution.resolve(scenario, robot)")
        if self.constraints is None:
            object.__setattr__(self, "constraints", scenario.constraints)
        keys = (TEST_KEYS[0] if self.test_q_rad is None else "test_q_rad (in deg)",
                TEST_KEYS[1] if self.test_force_N is None else "test_force_N")
        test_q = scenario.test_pose_rad if self.test_q_rad is None else self.test_q_rad
        test_q = np.atleast_2d(np.asarray(test_q, dtype=float))
        force = scenario.test_force_N if self.test_force_N is None else self.test_force_N
        force = np.broadcast_to(np.asarray(force, dtype=float), test_q.shape[:-1] + (3,)).copy()
        object.__setattr__(self, "test_q_rad", test_q)
        object.__setattr__(self, "test_force_N", force)
        self._check_targets()
        self._validate(keys)

    def _check_targets(self) -> None:
        """Refuse targets the robot's tool lacks, or none, or one twice; default the test's."""
        valid = self.scenario.robot.targets
        targets = valid if self.targets is None else tuple(
            str(t) for t in ((self.targets,) if isinstance(self.targets, str) else self.targets))
        for target in (*targets, *(() if self.test_target is None else (self.test_target,))):
            if target not in valid:
                raise PlanningError(
                    f"target {target!r} is not a site of {self.scenario.robot.mjcf_path.name}'s "
                    f"tool; its targets are {', '.join(valid)} (sites smr and smr_<name> on the "
                    f"tool body): name one of them, or add the site to the model file")
        if not targets or len(set(targets)) != len(targets):
            raise PlanningError(f"targets {list(targets)}: name each target the experiments "
                                f"measure once, at least one (e.g. {list(valid)})")
        object.__setattr__(self, "targets", targets)
        if self.test_target is None:
            object.__setattr__(self, "test_target", targets[0])

    @property
    def target_indices(self) -> tuple[int, ...]:
        """The targets as indices into the robot's ``targets`` (a pose set's ``target``)."""
        return tuple(self.scenario.robot.targets.index(t) for t in self.targets)

    def _validate(self, test_keys: tuple[str, str]) -> None:
        p = len(self.parameters)
        if not isinstance(self.m, (int, np.integer)) or self.m < 1:
            raise PlanningError(f"the number of experiments m must be a positive integer, got {self.m}")
        if 3 * self.m < p:
            need = -(-p // 3)
            raise PlanningError(
                f"m = {self.m} experiments give {3 * self.m} equations for {p} parameters "
                f"({', '.join(self.parameters.names)}); use m >= {need}"
            )
        n = self.robot.n_joints
        if self.test_q_rad.shape[-1] != n:
            raise PlanningError(f"test poses of the {n}-joint {self.robot.mjcf_path.name} need {n} "
                                f"joint values, got shape {self.test_q_rad.shape}")
        if self.loaded and not 0.0 <= self.min_force_N <= self.max_force_N:
            raise PlanningError(
                f"min_force_N = {self.min_force_N} N must lie in [0, {self.max_force_N}] N "
                f"(the load rating); lower it"
            )
        check_loads_allowed(self.scenario.scenario, self.constraints, self.parameters)
        check_test_conditions(self.test_q_rad, self.test_force_N, self.constraints, self.robot,
                              test_keys)
        from testbed.criteria.registry import check_criterion
        from testbed.estimator.observation import observation_matrix

        check_criterion(self.criterion)
        if not np.any(observation_matrix(self.chain.forward(self.test_q_rad), self.test_wrench,
                                         self.parameters)):
            refuse(test_keys[1], self.test_force_N[0] if len(self.test_force_N) == 1
                   else self.test_force_N, f"moves the SMR at the test pose by none of the "
                   f"identified {', '.join(self.parameters.names)}, so rho0 = 0 for every plan",
                   "give the test pose its process force, or identify geometric parameters")
        probe = np.random.default_rng(0)
        self.feasibility.sample_configurations(
            probe, _FEASIBILITY_PROBE, loaded=self.loads_required, max_draws=_FEASIBILITY_DRAWS
        )

    @property
    def robot(self) -> RobotModel:
        return self.scenario.robot

    @property
    def parameters(self) -> ParameterSet:
        """The identified set on the robot."""
        return self.scenario.parameters

    @functools.cached_property
    def chain(self) -> SerialChain:
        return SerialChain.from_robot(self.robot)

    @functools.cached_property
    def feasibility(self) -> Feasibility:
        return Feasibility.of(self.scenario, self.chain, self.constraints)

    @property
    def loaded(self) -> bool:
        """Whether load magnitudes are free variables of the plan."""
        return self.scenario.loaded

    @property
    def loads_required(self) -> bool:
        return self.scenario.loaded and self.scenario.loads_required

    @property
    def joint_bounds_rad(self) -> tuple[np.ndarray, np.ndarray]:
        """The joint limits (C1) the planners clip to, a hair inside the robot's, in [rad]."""
        return (self.robot.lower_rad + _JOINT_MARGIN_RAD, self.robot.upper_rad - _JOINT_MARGIN_RAD)

    @property
    def max_force_N(self) -> float:
        return float(min(self.scenario.max_force_N, self.constraints.max_force_N))

    @property
    def test_wrench(self) -> Wrench:
        return Wrench(self.test_force_N, np.zeros_like(self.test_force_N))

    def with_m(self, m: int) -> PlanningProblem:
        """The same problem with another number of experiments."""
        return PlanningProblem(self.scenario, m, self.criterion, self.test_q_rad,
                               self.test_force_N, self.constraints, self.min_force_N,
                               self.targets, self.test_target)

    def force_vectors(self, force_N: np.ndarray) -> np.ndarray:
        """Load magnitudes (...,) [N] as force vectors (..., 3) pulling down, in [N]."""
        return np.asarray(force_N, dtype=float)[..., None] * LOAD_DIRECTION + 0.0  # no -0.0

    def sample_experiments(self, rng: np.random.Generator, n: int):
        """``n`` random feasible experiments: configurations (n, n_joints) [rad] and loads (n,) [N].

        Unloaded scenarios get zero loads. Where every experiment is loaded, configurations are
        drawn with C3 binding and loads uniformly in [min_force_N, max_force_N]; otherwise
        half of the configurations are drawn with C3 binding, the rest free, and those that meet
        C3 carry a uniform load, the rest none.
        """
        q = self.feasibility.sample_configurations(rng, n, loaded=self.loads_required)
        force = np.zeros(n)
        if self.loaded:
            # at least 1 N, unless C2 allows less: numpy would draw above a high below the low
            low = min(max(self.min_force_N, 1.0), self.max_force_N)
            force = rng.uniform(low, self.max_force_N, size=n)
            if not self.loads_required:
                # half of the experiments are drawn where a load may hang, so that the compliances
                # are excited; the others keep a load only where C3 happens to hold
                hang = rng.random(n) < 0.5
                if hang.any():
                    q[hang] = self.feasibility.sample_configurations(rng, int(hang.sum()), True)
                force = np.where(self.feasibility.is_feasible(q, self.force_vectors(force)), force, 0.0)
        return q, force

    def is_feasible(self, q_rad: np.ndarray, force_N: np.ndarray) -> np.ndarray:
        """Whether each experiment, its pose as the controller takes it (rounded to its
        resolution), meets every constraint, shape (...)."""
        q = self.robot.round_to_controller(q_rad)
        ok = self.feasibility.is_feasible(q, self.force_vectors(force_N))
        f = np.asarray(force_N)
        ok &= f <= self.max_force_N  # C2 as the scenario narrows it, not only as the cell does
        if self.loaded:
            ok &= (f >= self.min_force_N - 1e-9) | ((not self.loads_required) & (f == 0.0))
        return ok
