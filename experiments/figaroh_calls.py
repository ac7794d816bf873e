"""FIGAROH 1.0.2's own functions called on a robot of ``assets/``: its base parameters, its
D-optimal designs, and the planners' runs in processes of their own (time and peak memory).

FIGAROH (the optional peer, README "Optional peer: FIGAROH") reads the robot's MJCF through
``pinocchio.buildModelFromMJCF``; its tool frame is the robot's first target site (``smr``,
which pinocchio makes an operational frame). Its calibration model is ``full_params`` (six
placement parameters per joint), measured in position only, as the tracker measures. Everything
FIGAROH is imported here and only here, inside the functions, so that the testbed and the report
run without it.

What is FIGAROH's and what is ours:

- **Base parameters**: FIGAROH's ``calculate_base_kinematics_regressor`` (its QR on 200 random
  poses of its own seeded sampler, at the tolerance 1e-6 its calibration uses), then what its
  ``BaseCalibration.create_param_list`` does with the base frame and the tip unknown:
  ``add_base_name`` (renames the first six base parameters ``base_*``), ``add_pee_name`` (the
  tip's three coordinates) and ``eliminate_absorbed_parameters`` (its
  ``select_identifiable_parameters`` on its ``measurement_jacobian``; here at the candidate pool's
  poses and the nominal frames, where FIGAROH takes the measured poses and its closed-form frame
  guess). The count with the base frame's six *prepended* instead is ours, to show what the
  renaming costs.
- **Designs**: FIGAROH's ``SOCPOptimizer`` (the D-optimal relaxation, picos + cvxopt) and
  ``Detmax`` (its exchange) on the information matrices ``BaseOptimalCalibration`` builds from its
  base regressor of the pool (``rearrange_rb``, ``sub_info_matrix``); its automatic counts are its
  ``_select_by_threshold`` (weights above 1e-5) and ``_select_by_iroc`` (the D-criterion's
  plateau). A plan of m poses from the SOCP is its m heaviest weights, as the IROC rule takes them.
"""

from __future__ import annotations

import random
import resource
import time
import warnings
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

MEASURED = [True, True, True, False, False, False]  # position only: the tracker's three coordinates
_STRUCTURE_TOLERANCE = 1e-6  # FIGAROH's BaseCalibration.create_param_list passes this to its QR
_ABSORBED_TOLERANCE = 1e-4  # its eliminate_absorbed_parameters' default
INSTALL = ("python3 -m venv VENV && . VENV/bin/activate && pip install -e .[test] && "
           "pip install --no-deps figaroh==1.0.2 && pip install pin picos==2.6.2 numdifftools "
           "pyyaml pandas scipy matplotlib cvxopt meshcat rospkg ndcurves")


def figaroh_missing() -> str | None:
    """None when FIGAROH and the solvers its designs need import; else what is missing and how
    to install it (README "Optional peer: FIGAROH")."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            import cvxopt  # noqa: F401
            import figaroh.calibration.calibration_tools  # noqa: F401
            import figaroh.optimal.base_optimal_calibration  # noqa: F401
            import picos  # noqa: F401
    except ImportError as exc:
        return (f"FIGAROH, the optional peer, is not installed ({exc}): install it into a venv of "
                f"its own with: {INSTALL} (README, \"Optional peer: FIGAROH\")")
    return None


def figaroh_version() -> str:
    from importlib.metadata import version

    return version("figaroh")


@dataclass(frozen=True)
class FigarohRobot:
    """A robot file as FIGAROH sees it: pinocchio's model of the MJCF and FIGAROH's
    calibration settings (``calib_config``) for position measurements of ``tool_frame``."""

    model: object
    data: object
    config: dict

    @classmethod
    def of(cls, mjcf_path, tool_frame: str, samples: int) -> FigarohRobot:
        """FIGAROH's reading of ``mjcf_path`` with ``samples`` configurations per regressor."""
        import pinocchio as pin
        from figaroh.calibration.calibration_tools import unified_to_legacy_config

        model = pin.buildModelFromMJCF(str(mjcf_path))
        wrapper = pin.RobotWrapper(model)
        config = unified_to_legacy_config(wrapper, {
            "kinematics": {"base_frame": "universe", "tool_frame": tool_frame},
            "parameters": {"calibration_level": "full_params"},
            "measurements": {"markers": [{"measurable_dof": MEASURED}], "poses": {}},
            "data": {"number_of_samples": int(samples)}})
        config["known_baseframe"] = config["known_tipframe"] = False  # a tracker in its own frame
        return cls(model, wrapper.data, config)

    def fresh_config(self, samples: int) -> dict:
        """A copy of the settings for ``samples`` configurations (FIGAROH appends to its lists)."""
        config = dict(self.config, param_name=[], NbSample=int(samples))
        return config


def base_parameters(robot: FigarohRobot, q_rad: np.ndarray) -> dict:
    """FIGAROH's base parameters of ``robot`` with the base frame and the tip unknown.

    Args:
        q_rad: Poses of the absorbed-parameter check, shape (n, n_joints), in [rad].

    Returns:
        ``joint_base`` (its QR's base columns of the joints' placements, with their regrouped
        expressions in ``joint_expressions``), ``renamed_away`` (the six it renames ``base_*``),
        ``absorbed`` (what its check then drops), ``count`` (what FIGAROH calibrates) and
        ``count_base_prepended`` (the same check with the base frame's six added in front
        instead of renaming).
    """
    from figaroh.calibration.calibration_tools import (
        add_base_name,
        add_pee_name,
        calculate_base_kinematics_regressor,
    )
    from figaroh.calibration.parameter import BASE_TPL

    config = robot.fresh_config(200)
    _, _, _, expressions, _ = calculate_base_kinematics_regressor(
        [], robot.model, robot.data, config, tol_qr=_STRUCTURE_TOLERANCE)
    joint_base = list(config["param_name"])
    renamed = dict(config, param_name=list(joint_base))
    add_base_name(renamed)
    add_pee_name(renamed)
    prepended = dict(config, param_name=list(BASE_TPL) + joint_base)
    add_pee_name(prepended)
    absorbed = _absorbed(robot, renamed, q_rad)
    return {"joint_base": joint_base, "joint_expressions": list(expressions),
            "renamed_away": joint_base[:len(BASE_TPL)], "absorbed": absorbed,
            "count": len(renamed["param_name"]) - len(absorbed),
            "count_base_prepended": (len(prepended["param_name"])
                                     - len(_absorbed(robot, prepended, q_rad)))}


def _absorbed(robot: FigarohRobot, config: dict, q_rad: np.ndarray) -> list[str]:
    """What FIGAROH's ``eliminate_absorbed_parameters`` drops: joint parameters the frames (always
    kept) and earlier joint parameters explain, on its measurement Jacobian at nominal."""
    from figaroh.calibration.calibration_tools import (
        measurement_jacobian,
        select_identifiable_parameters,
    )
    from figaroh.calibration.parameter import BASE_TPL, EE_TPL

    names = list(config["param_name"])
    frames = [n for n in names if n in BASE_TPL or n in {f"{e}_1" for e in EE_TPL}]
    config = dict(config, NbSample=len(q_rad))
    jacobian = measurement_jacobian(robot.model, robot.data, np.zeros(len(names)),
                                    np.asarray(q_rad, dtype=float), config)
    _, dropped = select_identifiable_parameters(jacobian, names, frames, tol=_ABSORBED_TOLERANCE)
    return list(dropped)


def information_matrices(robot: FigarohRobot, q_rad: np.ndarray) -> list[np.ndarray]:
    """FIGAROH's information matrix of each pose, RᵢᵀRᵢ of its base regressor (its optimal
    calibration's ``calculate_regressor``: the QR at its default tolerance), shape (b, b) each."""
    from figaroh.calibration.calibration_tools import calculate_base_kinematics_regressor
    from figaroh.optimal.base_optimal_calibration import BaseOptimalCalibration

    q = np.asarray(q_rad, dtype=float)
    config = robot.fresh_config(len(q))
    _, regressor, *_ = calculate_base_kinematics_regressor(q, robot.model, robot.data, config)
    rows = BaseOptimalCalibration.rearrange_rb(None, regressor, config)
    matrices, _ = BaseOptimalCalibration.sub_info_matrix(None, rows, config)
    return matrices


def d_criterion(matrices: list[np.ndarray], chosen) -> float:
    """FIGAROH's D-criterion of a plan (``Detmax.get_critD``): det(Σ Xᵢ)^(1/b) over ``chosen``
    (pool indices, a repeated one counted each time)."""
    import picos as pc

    return float(pc.DetRootN(sum(matrices[i] for i in chosen)))


def min_configurations(robot: FigarohRobot) -> int:
    """FIGAROH's least count of a ``full_params`` design (``BaseOptimalCalibration.__init__``)."""
    config = robot.config
    return int(len(config["actJoint_idx"]) * 6 / config["calibration_index"]) + 1


def socp_weights(matrices: list[np.ndarray], config: dict) -> dict[int, float]:
    """FIGAROH's SOCP relaxation: the weights of the pool's poses, heaviest first."""
    from figaroh.optimal.base_optimal_calibration import SOCPOptimizer

    _, ranked = SOCPOptimizer(dict(enumerate(matrices)), dict(config, NbSample=len(matrices))).solve()
    return {int(i): float(w) for i, w in ranked.items()}


def automatic_counts(matrices: list[np.ndarray], ranked: dict[int, float], least: int) -> dict:
    """FIGAROH's own plan sizes from the SOCP's weights: ``threshold`` (every weight above its
    1e-5) and ``iroc`` (where its D-criterion stops growing)."""
    from figaroh.optimal.base_optimal_calibration import BaseOptimalCalibration

    shim = SimpleNamespace(w_dict_sort=ranked, _subX_list=matrices, minNbChosen=least)
    threshold = BaseOptimalCalibration._select_by_threshold(shim)
    iroc = BaseOptimalCalibration._select_by_iroc(shim)
    return {"threshold": len(threshold), "iroc": len(iroc)}


def detmax(matrices: list[np.ndarray], m: int, seed: int) -> list[int]:
    """FIGAROH's Detmax plan of m poses from the pool (indices; it may repeat a pose: its
    candidates to add include the poses already chosen), its random start seeded."""
    from figaroh.optimal.base_optimal_calibration import Detmax

    class _Recording(Detmax):
        # FIGAROH 1.0.2's main_algo keeps the chosen set in a local variable (self.cur_set stays
        # empty); its last criterion evaluation is of that set, so the set is taken from there
        def get_critD(self, chosen):
            self.last = list(chosen)
            return super().get_critD(chosen)

    random.seed(seed)
    search = _Recording(dict(enumerate(matrices)), m)
    history = search.main_algo()
    chosen = [int(i) for i in search.last]
    if len(chosen) != m or (history and not np.isclose(d_criterion(matrices, chosen), history[-1])):
        raise RuntimeError(f"FIGAROH's Detmax ended on {len(chosen)} poses for m = {m}, not the "
                           f"set of its last criterion: the recording no longer matches its code")
    return chosen


def peak_rss_mb() -> float:
    """The calling process's peak resident memory so far, in [MB] (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def run_planner(task: dict) -> dict:
    """One planner's runs in a process of its own (so that its peak memory is its own).

    ``task``: ``planner`` (``socp``, ``detmax`` or ``hybrid``), ``mjcf``, ``pool_q_rad`` (the
    candidates, (n, n_joints) [rad]), ``ms`` (plan sizes, run in this order), ``seed``,
    ``quick`` (the hybrid's quick budget). Returns per run: the plan (pool indices, or the
    hybrid's poses), wall and CPU time [s], and the process's peak memory after the run [MB]
    beside its peak before the first (the imports, the robot and the pool's regressor).
    """
    from testbed.bench.single_core import pin_one_core

    pin_one_core()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # ndcurves' converter, imported by figaroh, warns
        return _RUNNERS[task["planner"]](task)


def _timed(fn):
    wall, cpu = time.perf_counter(), time.process_time()
    value = fn()
    return value, time.perf_counter() - wall, time.process_time() - cpu


def _figaroh_setup(task):
    pool = np.asarray(task["pool_q_rad"], dtype=float)
    robot = FigarohRobot.of(task["mjcf"], task["tool_frame"], len(pool))
    return robot, information_matrices(robot, pool)


def _socp_runs(task) -> dict:
    robot, matrices = _figaroh_setup(task)
    before = peak_rss_mb()
    ranked, wall, cpu = _timed(lambda: socp_weights(matrices, robot.config))
    counts = automatic_counts(matrices, ranked, min_configurations(robot))
    return {"ranked": list(ranked), "weights": list(ranked.values()), "counts": counts,
            "wall_time_s": wall, "cpu_time_s": cpu, "peak_rss_mb": peak_rss_mb(),
            "baseline_rss_mb": before}


def _detmax_runs(task) -> dict:
    _, matrices = _figaroh_setup(task)
    before, runs = peak_rss_mb(), []
    for m in task["ms"]:
        chosen, wall, cpu = _timed(lambda m=m: detmax(matrices, m, task["seed"]))
        runs.append({"m": m, "chosen": chosen, "wall_time_s": wall, "cpu_time_s": cpu,
                     "peak_rss_mb": peak_rss_mb()})
    return {"runs": runs, "baseline_rss_mb": before}


def _hybrid_runs(task) -> dict:
    from experiments.common import paper_planner
    from testbed.executors import make_executor
    from testbed.planning.problem import PlanningProblem
    from testbed.resolution import resolve
    from testbed.robot.robot_model import load_robot

    scenario = resolve(task["scenario"], load_robot(task["mjcf"]))
    before, runs = peak_rss_mb(), []
    with make_executor(1) as serial:
        for m in task["ms"]:
            planner = paper_planner("hybrid", task["quick"])
            plan, wall, cpu = _timed(lambda m=m, p=planner: p.plan(PlanningProblem(scenario, m),
                                                                   task["seed"], serial))
            runs.append({"m": m, "q_rad": plan.experiments.q_rad.tolist(), "rho0_mm": plan.rho0_mm,
                         "wall_time_s": wall, "cpu_time_s": cpu, "peak_rss_mb": peak_rss_mb()})
    return {"runs": runs, "baseline_rss_mb": before}


_RUNNERS = {"socp": _socp_runs, "detmax": _detmax_runs, "hybrid": _hybrid_runs}
