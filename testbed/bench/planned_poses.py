"""``python -m testbed.bench planned-poses [--poses N] [--m M] [--robot NAME ...]``: do planned poses
keep the robot's collision clearance, the controller's steps, each pose once?

Every planner, at budgets too small to plan well but through all of its stages, plans seed after
seed on each shipped robot in the geometric scenario (no cell) until it has written ``--poses``
poses (10,000 by default); each pose is then measured here, independently of the planners'
feasibility code: MuJoCo's ``mj_geomDistance`` pair by pair on the asset folder's own
``scene.xml``, between links that are not adjacent (welds counted as one body; the file's
``<contact>`` exclusions honoured) and between each link and the floor (the base, welded to the
world, excepted). Printed per planner and robot: the poses planned, how many lie within the 20 mm
clearance (and how many overlap outright), how many angles are off the 0.001° steps, and how many
poses repeat an earlier one of their plan (a repetition plan's asked-for repeats not counted).

The script uses only what every version of the testbed has (the planners, the problem, the
scenario), so that it measures older code too: run it as a file with that code on the path, e.g.
``PYTHONPATH=/old/checkout python testbed/bench/planned_poses.py --assets assets``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

_ARMS = {"kr270": "kuka_kr270/kr270.xml", "iiwa14": "kuka_iiwa_14/iiwa14.xml",
         "ur5e": "universal_robots_ur5e/ur5e.xml", "fanuc": "fanuc_r2000ic_165f/r2000ic_165f.xml"}
_CLEARANCE_MM = 20.0
_STEP_DEG = 0.001
_SHORT = {"iterations": 10}
_TINY_GA = {"population": 4, "generations": 2, "elite": 1}
# (planner, its [plan.settings] at a tiny budget, repeat)
_SETTINGS = {
    "random": ("random", {"plans": 1, "plans_per_task": 1}, 1),
    "gradient": ("gradient", {"starts": 1, "starts_per_task": 1, "descent": _SHORT}, 1),
    "genetic": ("genetic", {"runs": 1, "evolution": _TINY_GA}, 1),
    "hybrid": ("hybrid", {"runs": 1, "evolution": _TINY_GA, "descent": _SHORT}, 1),
    "exchange": ("exchange", {"starts": 1, "pool": 120, "sweeps": 1, "starts_per_task": 1}, 1),
    "repetition": ("random", {"plans": 1, "plans_per_task": 1}, 2),
}


class _PairDistances:
    """The least distance [mm] of a robot's checked pairs, ``mj_geomDistance`` one pair at a time."""

    def __init__(self, scene_xml: Path) -> None:
        import mujoco

        self.mujoco = mujoco
        m = self.model = mujoco.MjModel.from_xml_path(str(scene_xml))
        self.data = mujoco.MjData(m)
        weld = m.body_weldid
        excluded = {frozenset((weld[s >> 16], weld[s & 0xFFFF])) for s in m.exclude_signature}
        floor = m.geom("floor").id
        geoms = [g for g in range(m.ngeom) if (m.geom_contype[g] or m.geom_conaffinity[g])
                 and g != floor]
        self.pairs = [(floor, g) for g in geoms if weld[m.geom_bodyid[g]] != 0]
        for i, a in enumerate(geoms):
            for b in geoms[i + 1:]:
                body_a, body_b = weld[m.geom_bodyid[a]], weld[m.geom_bodyid[b]]
                adjacent = weld[m.body_parentid[body_a]] == body_b or \
                    weld[m.body_parentid[body_b]] == body_a
                if body_a != body_b and not adjacent and frozenset((body_a, body_b)) not in excluded:
                    self.pairs.append((a, b))

    def least_mm(self, q_rad: np.ndarray) -> np.ndarray:
        m, d, distance = self.model, self.data, self.mujoco.mj_geomDistance
        out = np.empty(len(q_rad))
        for i, q in enumerate(q_rad):
            d.qpos[: len(q)] = q
            self.mujoco.mj_kinematics(m, d)
            out[i] = min(distance(m, d, a, b, 0.2, None) for a, b in self.pairs)
        return out * 1000.0


def _planned(robot, name: str, poses: int, m: int):
    """Plans of ``name`` over seeds 0, 1, … until ``poses`` poses: their configurations (P, n)
    [rad], the controller's angles (P, n) [deg] as the plan file holds them, and the count of
    poses that repeat one of their plan (beyond what repetition asks)."""
    from testbed.campaign.planner_settings import build_planner
    from testbed.planning.problem import PlanningProblem
    from testbed.resolution import resolve
    from testbed.scenario import get_scenario

    planner_name, settings, repeat = _SETTINGS[name]
    problem = PlanningProblem(resolve(get_scenario("geometric"), robot), m * repeat)
    planner = build_planner(planner_name, settings, repeat)
    q, shown, repeated, seed = [], [], 0, 0
    while sum(len(x) for x in q) < poses:
        plan = planner.plan(problem, seed=seed)
        seed += 1
        frame = plan.experiments.to_frame(robot)
        distinct = frame[list(robot.joint_columns)].to_numpy()[::repeat]
        rounded = np.round(distinct / _STEP_DEG)
        repeated += len(rounded) - len(np.unique(rounded, axis=0))
        q.append(plan.experiments.q_rad[::repeat])
        shown.append(distinct)
    return np.concatenate(q)[:poses], np.concatenate(shown)[:poses], repeated, seed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m testbed.bench planned-poses")
    parser.add_argument("--poses", type=int, default=10_000, help="poses per planner and robot")
    parser.add_argument("--m", type=int, default=12, help="poses of a plan (default 12, enough for "
                        "the iiwa's 30 parameters)")
    parser.add_argument("--robot", nargs="*", default=list(_ARMS), choices=list(_ARMS))
    parser.add_argument("--planner", nargs="*", default=list(_SETTINGS), choices=list(_SETTINGS))
    parser.add_argument("--assets", default=str(Path(__file__).resolve().parents[2] / "assets"),
                        help="the folder of the scenes the poses are measured in")
    args = parser.parse_args(argv)
    from testbed.robot.robot_model import load_robot

    print(f"planned poses in the geometric scenario, measured by mj_geomDistance pair by pair; "
          f"clearance {_CLEARANCE_MM:g} mm, steps {_STEP_DEG:g} deg")
    print(f"{'robot':<7} {'planner':<11} {'poses':>6} {'plans':>6} {'< clear.':>9} {'overlap':>8} "
          f"{'off step':>9} {'repeated':>9} {'time':>7}")
    for arm in args.robot:
        robot = load_robot(Path(args.assets) / _ARMS[arm])
        reference = _PairDistances(Path(args.assets) / _ARMS[arm].split("/")[0] / "scene.xml")
        for name in args.planner:
            start = time.perf_counter()
            q, shown, repeated, plans = _planned(robot, name, args.poses, args.m)
            least = reference.least_mm(q)
            steps = shown / _STEP_DEG
            off = int(np.any(np.abs(steps - np.rint(steps)) > 1e-6, axis=1).sum())
            print(f"{arm:<7} {name:<11} {len(q):>6} {plans:>6} "
                  f"{int((least < _CLEARANCE_MM - 1e-3).sum()):>9} {int((least < 0).sum()):>8} "
                  f"{off:>9} {repeated:>9} {time.perf_counter() - start:>6.0f}s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
