"""A plan: the experiments a planner chose, what they are worth, and how they were found.

``Plan.write("plan.csv")`` writes the experiments in the column format of the measure command (the
robot's joint columns, ``q1_deg … qn_deg``, multiples of the controller's resolution, then the
loads) and ``plan.json`` beside it (ρ0,
conditioning, planner, settings, seed, evaluations, wall time, the convergence history, the robot's
model file and, for the GA and the hybrid, the GA's best value per generation), both atomically.

Beside the plan, a planner's result records the stages experiments plot (Wu et al. Figures 1 and
2): :class:`GeneticHistory`, each GA run's best value generation by generation, and
:class:`HybridStages`, the hybrid's starting plans (the GA's results) and the gradient's solutions.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from testbed.atomic import write_csv, write_json
from testbed.errors import InputError
from testbed.pose_set import PoseSet
from testbed.robot.robot_model import RobotModel, model_label

HISTORY_COLUMNS = ("evaluations", "time_s", "best")
_STEP_ROUND_OFF = 1e-6  # of a step: a value this near a multiple of the resolution is on it
_DECIMALS = 12  # a multiple of the resolution, written to the digits of its decimal steps


@dataclass(frozen=True, eq=False)  # holds arrays: compare fields, not objects
class GeneticHistory:
    """The best value of each GA run, generation by generation (Wu et al. Figure 1).

    Attributes:
        best_by_generation: Shape (runs, generations + 1), in the criterion's unit (ρ0 in [mm]
            for ``rho0``). Column 0 is the best member of a run's initial population, column g
            the best after generation g; rows in run order (the order of the seed's streams, not
            of completion). Elitism keeps every row non-increasing, and its last column is the
            run's result.
    """

    best_by_generation: np.ndarray

    @property
    def runs(self) -> int:
        return self.best_by_generation.shape[0]

    @property
    def generations(self) -> int:
        return self.best_by_generation.shape[1] - 1

    @property
    def final(self) -> np.ndarray:
        """Each run's result, shape (runs,)."""
        return self.best_by_generation[:, -1]


@dataclass(frozen=True, eq=False)  # holds arrays: compare fields, not objects
class HybridStages:
    """The hybrid's two stages, start by start (Wu et al. Figure 2); S starts, best GA result first.

    Attributes:
        ga_run: Shape (S,): the GA run (0-based, a row of :class:`GeneticHistory`) whose result
            is the start.
        start_q_rad: Shape (S, m, n): the starting plans, the GA runs' results, in [rad].
        start_force_N: Shape (S, m): their load magnitudes, in [N].
        start_rho0_mm: Shape (S,): their ρ0, Wu et al. eq. 14, in [mm].
        solution_q_rad: Shape (S, m, n): the plan the gradient descent reached from each start,
            in [rad].
        solution_force_N: Shape (S, m): its load magnitudes, in [N].
        solution_rho0_mm: Shape (S,): its ρ0, in [mm]; never above the start's (the descent
            keeps the best feasible plan it visits, the start among them).
    """

    ga_run: np.ndarray
    start_q_rad: np.ndarray
    start_force_N: np.ndarray
    start_rho0_mm: np.ndarray
    solution_q_rad: np.ndarray
    solution_force_N: np.ndarray
    solution_rho0_mm: np.ndarray

    @property
    def starts(self) -> int:
        return len(self.ga_run)


@dataclass(frozen=True, eq=False)  # holds arrays: compare fields, not objects
class Plan:
    """A planner's result.

    Attributes:
        experiments: The m experiments (configurations and wrenches).
        rho0_mm: Predicted accuracy at the test pose(s), Wu et al. eq. 14, in [mm].
        criterion: Name of the criterion optimised; ``value`` its value (to minimise).
        value: The criterion value of the plan (ρ0 in [mm] for ``rho0``).
        conditioning: Condition number of the Jacobi-scaled information matrix.
        scenario: Scenario name.
        planner: Planner name.
        settings: The planner's settings.
        seed: The seed the plan depends on (and only it).
        evaluations: Criterion (or criterion + gradient) evaluations spent.
        wall_time_s: Wall time of the search, in [s].
        history: Best value found against evaluations and wall time (columns ``HISTORY_COLUMNS``),
            one row per task in order of completion; the hybrid's GA tasks (one per run) come
            before its gradient tasks.
        outcomes: Summary (n, min, mean, max) of the values of every start, run or random plan the
            planner tried: the spread of Wu et al.'s Tables 1 and 3.
        ga_history: The GA's best value per generation and run (the GA and the hybrid; None for
            the other planners). Written to ``plan.json``.
        hybrid_stages: The hybrid's starting plans and solutions (None for the other planners).
            Not written to ``plan.json``: its 2 S plans would outweigh the plan's own numbers.
            A repetition's plan carries the stages of its search over m/k poses.
        robot: The robot planned for (its joint columns in ``plan.csv``).
    """

    experiments: PoseSet
    rho0_mm: float
    criterion: str
    value: float
    conditioning: float
    scenario: str
    planner: str
    settings: dict
    seed: int
    evaluations: int
    wall_time_s: float
    history: pd.DataFrame = field(repr=False)
    outcomes: dict = field(default_factory=dict)
    ga_history: GeneticHistory | None = field(default=None, repr=False)
    hybrid_stages: HybridStages | None = field(default=None, repr=False)
    robot: RobotModel = field(kw_only=True, repr=False)

    @property
    def m(self) -> int:
        return len(self.experiments)

    def metadata(self) -> dict:
        """Everything but the experiments and the hybrid's stages, JSON-ready."""
        meta = {
            "scenario": self.scenario,
            "m": self.m,
            "rho0_mm": self.rho0_mm,
            "criterion": self.criterion,
            "value": self.value,
            "conditioning": self.conditioning,
            "planner": self.planner,
            "settings": _jsonable(self.settings),
            "seed": self.seed,
            "evaluations": int(self.evaluations),
            "wall_time_s": self.wall_time_s,
            "outcomes": self.outcomes,
            "history": {c: self.history[c].tolist() for c in HISTORY_COLUMNS},
        }
        meta["robot"] = model_label(self.robot.mjcf_path)
        if self.ga_history is not None:
            meta["ga_history"] = {"best_by_generation": self.ga_history.best_by_generation.tolist()}
        return meta

    def write(self, path_csv: str | Path) -> tuple[Path, Path]:
        """Write ``plan.csv`` and ``plan.json`` beside it; returns both paths."""
        path_csv = Path(path_csv)
        path_json = path_csv.with_suffix(".json")
        write_csv(path_csv, _on_controller_steps(self.experiments.to_frame(self.robot), self.robot))
        write_json(path_json, self.metadata())
        return path_csv, path_json

    @classmethod
    def read(cls, path_csv: str | Path, robot: RobotModel) -> Plan:
        """Read a plan written by :meth:`write` (the CSV and the JSON beside it) for ``robot``."""
        path_csv = Path(path_csv)
        path_json = path_csv.with_suffix(".json")
        experiments = PoseSet.read_csv(path_csv, robot)
        if not path_json.is_file():
            raise InputError(f"{path_json} is missing: a plan is read from its CSV and its JSON")
        try:
            meta = json.loads(path_json.read_text(encoding="utf-8"))
            history = pd.DataFrame({c: meta["history"][c] for c in HISTORY_COLUMNS})
            return cls(experiments, float(meta["rho0_mm"]), meta["criterion"],
                       float(meta["value"]), float(meta["conditioning"]), meta["scenario"],
                       meta["planner"], meta["settings"], int(meta["seed"]),
                       int(meta["evaluations"]), float(meta["wall_time_s"]), history,
                       meta.get("outcomes", {}), _read_ga_history(meta), robot=robot)
        except (json.JSONDecodeError, KeyError, TypeError, ValueError) as exc:
            raise InputError(f"{path_json} is not a plan's metadata: {exc}") from exc


def _on_controller_steps(frame: pd.DataFrame, robot: RobotModel) -> pd.DataFrame:
    """The table with each joint value a planner rounded to the controller's resolution written as
    that multiple of it (``12.345``, not the ``12.345000000000001`` of its trip through radians);
    a value off the steps (a plan made elsewhere) is written as it is."""
    frame = frame.copy()
    for column, step in zip(robot.joint_columns, robot.controller_resolution_deg, strict=True):
        steps = frame[column].to_numpy() / step
        on_step = np.abs(steps - np.rint(steps)) < _STEP_ROUND_OFF
        frame[column] = np.where(on_step, np.round(np.rint(steps) * step, _DECIMALS), frame[column])
    return frame


def _read_ga_history(meta: dict) -> GeneticHistory | None:
    """The GA history of a plan's metadata (None in the plans of other planners)."""
    if "ga_history" not in meta:
        return None
    best = np.array(meta["ga_history"]["best_by_generation"], dtype=float)
    if best.ndim != 2:
        raise ValueError("ga_history.best_by_generation must hold one list of values per run")
    return GeneticHistory(best)


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value
