"""The simulated robot: one :class:`~testbed.truth.true_robot.TrueRobot` built as a MuJoCo model.

The model is the nominal MJCF edited through ``mujoco.MjSpec``:

- the geometric deviation by :func:`testbed.robot.perturbation.perturb_spec` (body positions and
  orientations, the SMR site, and joint ``ref`` lowered by the offset so that the body moves by
  ``qpos + offset``; the commanded value is the actuator's ``ctrl``, and with rigid servos
  ``qpos = ctrl``);
- the joint compliances as the servo gains, ``kp = 1/k`` and ``biasprm[1] = -kp`` (a joint the
  file gives no position servo gets one). A rigid joint (k = 0) keeps the file's gain in the model,
  which only the physics settle reads and which refuses rigid joints; the static solve holds such a
  joint exactly at its command;
- gravity off unless the truth asks for it (Wu et al. model external loads only). With gravity on,
  every measurement includes the sag of the links under their own (estimated) masses, at zero load
  too: an unmodelled effect for an estimator whose model has no gravity; with gravity, optionally
  the calibration tool's mass and the A2 weight compensator (:mod:`testbed.truth.gravity_loads`),
  all weighing the truth's ``mass_scale`` times their stated masses;
- the gears' transmission errors, where the truth has them
  (:mod:`testbed.truth.transmission_error`): each joint's servo holds the link at its command plus
  the error at that command, before the springs and the loads act;
- joint limits, contacts and the servos' force ranges off. The joint limits bound the *commands*
  (checked on input); a deflected arm may sit a hair beyond one. The collision geoms are for checking
  poses against a cell: adjacent links overlap in them by design, and a measurement involves no
  contact. The static solve knows no torque limit, so the physics settle ignores the force ranges
  too, and both describe one robot for every load (within the rating the ranges would never act:
  tests/test_actuator_limits.py).

The positions returned here are the noise-free truth: they go to the laser tracker
(:mod:`testbed.truth.laser_tracker`), and to validation, never to the estimator.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from testbed.errors import InputError
from testbed.pose_set import PoseSet
from testbed.robot.perturbation import perturb_spec
from testbed.robot.robot_model import RobotModel
from testbed.truth.gravity_loads import GravityLoads, add_gravity_loads, cell_loads
from testbed.truth.settle import PhysicsSettle
from testbed.truth.statics import Equilibrium, StaticSolver
from testbed.truth.true_robot import TrueRobot


class SimulatedRobot:
    """A perturbed, compliant robot in MuJoCo, and its static equilibria under loads.

    Args:
        truth: The robot to simulate.
        robot: The nominal description.
        gravity_loads: The tool's mass and the compensator, for a truth with gravity (default:
            none, the file's masses alone).

    Attributes:
        truth: The simulated robot's parameters.
        robot: The nominal description it was built from (its joint limits bound the commands).
        model: Its compiled ``MjModel``.
    """

    def __init__(self, truth: TrueRobot, robot: RobotModel,
                 gravity_loads: GravityLoads | None = None):
        self.truth = truth
        self.robot = robot
        if truth.deviation.parameters.space != self.robot.parameters:
            raise InputError(
                f"the true robot deviates from {truth.deviation.parameters.space.source}, not from "
                f"{self.robot.mjcf_path}; draw it for the robot it simulates"
            )
        self.model = build_model(truth, self.robot, gravity_loads)
        self._statics = {0: StaticSolver(self.model, truth.compliances_rad_per_Nm)}
        self._settle: PhysicsSettle | None = None

    @classmethod
    def with_cell_loads(cls, truth: TrueRobot, robot: RobotModel,
                        mass_scale: float = 1.0) -> SimulatedRobot:
        """The true robot as a scenario simulates it: under gravity with the cell's calibration
        tool and the robot's weight compensator (:func:`~testbed.truth.gravity_loads.cell_loads`),
        its links and tool weighing ``mass_scale`` times the masses the truth weighs (its own
        ``mass_scale`` times the stated ones; a truth with gravity only;
        :class:`~testbed.truth.gravity_loads.GravityLoads`)."""
        loads = cell_loads(truth, robot)
        if mass_scale != 1.0:
            loads = dataclasses.replace(loads or GravityLoads(), mass_scale=mass_scale)
        return cls(truth, robot, loads)

    def equilibrium(self, experiments: PoseSet, method: str = "statics") -> Equilibrium:
        """Rest states of the experiments, by the static solve or by the physics settle.

        Raises:
            InputError: a command outside the joint limits or an unknown method.
            ConvergenceError: naming the configuration and the load that did not converge.
        """
        self.robot.check_configurations(experiments.q_rad)
        experiments = self._transmitted(experiments)
        wrench = experiments.wrench.as_array
        if method == "statics" and experiments.target is not None:
            return self._each_target(experiments)
        if method == "statics":
            return self._statics[0].solve(experiments.q_rad, wrench)
        if method == "settle":
            rigid = [self.robot.joint_names[j]
                     for j in np.flatnonzero(self.truth.compliances_rad_per_Nm == 0)]
            if rigid:
                raise InputError(
                    f"the physics settle cannot hold a rigid joint ({', '.join(rigid)} has "
                    f"compliance 0, an infinite servo gain); use the static solve, or give the "
                    f"joint a small compliance"
                )
            if experiments.target is not None and np.any(experiments.target):
                raise InputError("the physics settle measures the smr site only; use the static "
                                 "solve for experiments on several targets")
            if self._settle is None:
                self._settle = PhysicsSettle(self.model)
            return self._settle.settle(experiments.q_rad, wrench)
        raise InputError(f"unknown equilibrium method '{method}'; use 'statics' or 'settle'")

    def _transmitted(self, experiments: PoseSet) -> PoseSet:
        """The experiments with each command moved by the gears' error at it (the link's angle
        before the springs act); unchanged for a truth without transmission errors."""
        error = self.truth.transmission_error
        if error is None:
            return experiments
        return dataclasses.replace(experiments,
                                   q_rad=experiments.q_rad + error.angle_error_rad(experiments.q_rad))

    def _each_target(self, experiments: PoseSet) -> Equilibrium:
        """The static solve of each row at its target site (where its load acts, what is read)."""
        m, n = experiments.q_rad.shape
        qpos, points, counts = np.empty((m, n)), np.empty((m, 3)), np.empty(m, dtype=int)
        for t in np.unique(experiments.target).tolist():
            if t not in self._statics:
                self._statics[t] = StaticSolver(self.model, self.truth.compliances_rad_per_Nm,
                                                site=self.robot.targets[t])
            rows = experiments.target == t
            part = self._statics[t].solve(experiments.q_rad[rows],
                                          experiments.wrench.as_array[rows])
            qpos[rows], points[rows], counts[rows] = part.qpos_rad, part.smr_mm, part.iterations
        return Equilibrium(qpos, points, counts)

    def smr_positions_mm(self, experiments: PoseSet) -> np.ndarray:
        """Noise-free target centres by the static solve (each row's target, the ``smr`` where
        none is named), shape (m, 3), in [mm], base frame."""
        return self.equilibrium(experiments, "statics").smr_mm

    def settled_smr_positions_mm(self, experiments: PoseSet) -> np.ndarray:
        """Noise-free SMR centres by the physics settle, shape (m, 3), in [mm], base frame."""
        return self.equilibrium(experiments, "settle").smr_mm


def build_model(truth: TrueRobot, robot: RobotModel,
                gravity_loads: GravityLoads | None = None) -> mujoco.MjModel:
    """Compile the MuJoCo model of one true robot from the robot's nominal MJCF."""
    spec = perturb_spec(robot.spec(), truth.deviation, robot)
    if not truth.gravity:
        if gravity_loads is not None:
            raise InputError("a tool mass, a weight compensator and a mass scale act only under "
                             "gravity; simulate a true robot with gravity = true, or pass no "
                             "gravity_loads")
        spec.option.gravity = np.zeros(3)
    else:
        loads = gravity_loads or GravityLoads()
        if truth.mass_scale != 1.0:  # the truth's own factor, and any a study puts on top of it
            loads = dataclasses.replace(loads, mass_scale=truth.mass_scale * loads.mass_scale)
        add_gravity_loads(spec, loads, robot)
    spec.option.disableflags |= (
        mujoco.mjtDisableBit.mjDSBL_LIMIT | mujoco.mjtDisableBit.mjDSBL_CONTACT
    )
    for actuator in spec.actuators:
        actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
    for j, k in enumerate(truth.compliances_rad_per_Nm):
        if k <= 0:
            continue
        if robot.servo_actuators[j] < 0:  # a joint the file leaves rigid gets a spring of its own
            servo = spec.add_actuator(name=f"testbed_spring_{robot.joint_names[j]}",
                                      target=robot.joint_names[j],
                                      trntype=mujoco.mjtTrn.mjTRN_JOINT)
            servo.set_to_position(kp=1.0 / k)
            continue
        actuator = spec.actuators[robot.servo_actuators[j]]
        gain = np.array(actuator.gainprm)
        bias = np.array(actuator.biasprm)
        gain[0], bias[1] = 1.0 / k, -1.0 / k
        actuator.gainprm, actuator.biasprm = gain, bias
    return spec.compile()
