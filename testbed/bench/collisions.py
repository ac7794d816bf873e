"""``python -m testbed.bench collisions [--n N] [--repeats R]``: the robot's own collision checks per
second, and what they cost the planners' sampler.

For each shipped robot: the check of :mod:`testbed.cell.robot_collisions` (its links that are not
adjacent and the floor, the 20 mm clearance) at N random configurations within the joint limits,
on one core, with the share of random poses that keep it, beside the alternative with no Python
loop over poses, timed interleaved with it (:mod:`testbed.bench.side_by_side`):
:func:`mujoco.rollout.rollout` of one step from every pose as an initial state, on one thread,
with a ``contact`` sensor counting the contacts MuJoCo reports (the same scene and margins, the
constraint solver at one iteration; its verdicts are demanded equal). A step runs the whole
forward dynamics beside the collision pass, which the check's ``mj_kinematics`` avoids. Then the
sampler's feasible configurations per second in the geometric scenario (C1-C4, the rounding to the
controller's steps and the collision check, :meth:`Feasibility.sample_configurations`).
"""

from __future__ import annotations

import argparse
import time

from testbed.cli.common import positive_int

_ARMS = ("kuka_kr270/kr270.xml", "kuka_iiwa_14/iiwa14.xml", "universal_robots_ur5e/ur5e.xml",
         "fanuc_r2000ic_165f/r2000ic_165f.xml")
_FOUND = 1  # the contact sensor's "found" field (mjtConDataField)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m testbed.bench collisions")
    parser.add_argument("--n", type=positive_int, default=20_000, help="configurations (default 20000)")
    parser.add_argument("--repeats", type=positive_int, default=3)
    args = parser.parse_args(argv)
    from testbed.bench.single_core import pin_one_core

    pin_one_core()
    import numpy as np

    from testbed.bench.side_by_side import Table, interleaved_best, load_average
    from testbed.cell.robot_collisions import RobotCollisions
    from testbed.errors import TestbedError
    from testbed.planning.problem import PlanningProblem
    from testbed.resolution import resolve
    from testbed.robot.robot_model import ASSETS_DIR, load_robot
    from testbed.scenario import get_scenario

    print(f"the robot's collision checks (links that are not adjacent, the floor; 20 mm), "
          f"N = {args.n:,} random configurations; CPU time of this process, best of "
          f"{args.repeats} interleaved rounds; {load_average()}\n")
    table = Table("rollout")
    for path in _ARMS:
        robot = load_robot(ASSETS_DIR / path)
        checks = RobotCollisions.cached(robot)
        q = robot.random_configurations(np.random.default_rng(0), args.n)
        rollout = _Rollout(checks)
        free = checks.collision_free(q)
        if not np.array_equal(rollout.collision_free(q), free):
            raise TestbedError(f"{robot.mjcf_path.name}: mujoco.rollout's verdicts differ from the "
                               f"check's")
        loop, rolled = interleaved_best([lambda f=checks.collision_free, q=q: f(q),
                                         lambda f=rollout.collision_free, q=q: f(q)], args.repeats)
        table.row(f"{robot.mjcf_path.name}: checks, one core ({free.mean():.1%} of random poses "
                  f"keep them)", "poses/s", args.n / loop, args.n / rolled)
        feasibility = PlanningProblem(resolve(get_scenario("geometric"), robot), 12).feasibility
        start = time.process_time()
        sampled = feasibility.sample_configurations(np.random.default_rng(1), 2000)
        table.row(f"{robot.mjcf_path.name}: the sampler's feasible poses, one core", "poses/s",
                  len(sampled) / (time.process_time() - start))
    table.note("rollout: mujoco.rollout, one step from each pose, a contact sensor's count, one "
               "thread; ratio = the check's rate over it")
    return 0


class _Rollout:
    """The robot's collision scene with a sensor of its contacts, stepped once from each pose by
    :func:`mujoco.rollout.rollout`."""

    def __init__(self, checks) -> None:
        import mujoco
        import numpy as np

        from testbed.cell.cell_model import MM_PER_M, set_check_options
        from testbed.cell.scene import robot_spec

        spec, _ = robot_spec(checks.robot, checks.floor)
        sensor = spec.add_sensor(name="contacts", type=mujoco.mjtSensor.mjSENS_CONTACT)
        sensor.intprm[0], sensor.intprm[2] = _FOUND, 1  # the count of every contact, one slot
        self.model = spec.compile()
        set_check_options(self.model, checks.clearance_mm / MM_PER_M)
        self.model.opt.iterations = 1  # the contacts are wanted, not their forces
        self.data = mujoco.MjData(self.model)
        self.kind = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.state = np.zeros(mujoco.mj_stateSize(self.model, self.kind))
        mujoco.mj_getState(self.model, self.data, self.state, self.kind)
        self.n = checks.robot.n_joints

    def collision_free(self, q):
        """Shape (N,): no contact reported at each configuration (N, n) [rad]."""
        import numpy as np
        from mujoco import rollout

        states = np.repeat(self.state[None], len(q), axis=0)
        states[:, 1 : 1 + self.n] = q  # the full physics state: the time, then qpos
        _, sensordata = rollout.rollout(self.model, self.data, states, nstep=1)
        return sensordata[:, 0, 0] == 0
