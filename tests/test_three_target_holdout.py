"""Three targets fitted together against three one-target fits, by the held-out check identify runs.

A KR 270 whose tool carries three SMRs, in a cell's tracker frame: the joint fit identifies one
chain, one registration and each target's placement; a one-target fit identifies the chain and the
registration again from its own target's rows. Both are the minimal sets of the same candidates
(every joint placement and offset, the targets, the base frame) as a scenario resolves them,
each one-target one on a copy of the model file that holds that target alone as its ``smr`` (one
SMR at a time, a model file each, as a real campaign's were first fitted). The truth is MuJoCo's, every
geometric parameter off and the tracker misregistered (10 mm, 0.5°), weightless, so that every
fit's model describes its own target exactly; the measurements carry the tracker's noise. Whole
poses are held out (leave-one-block-out over four groups of poses, :mod:`testbed.estimator.holdout`),
so no fit sees a held-out pose through another target.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from testbed.estimator.holdout import Folds, cross_validate
from testbed.estimator.minimal_set import candidates
from testbed.pose_set import PoseSet
from testbed.resolution import resolve
from testbed.robot.parameters import Deviation
from testbed.robot.robot_model import KR270_MJCF, load_robot
from testbed.scenario import TruthSpec, get_scenario
from testbed.scenario.tracker import TrackerSpec
from testbed.truth.laser_tracker import LaserTracker, TrackerPlacement
from testbed.truth.simulated_robot import SimulatedRobot
from testbed.truth.true_robot import TrueRobot

SIGMA_MM = 0.02
POSES, GROUPS = 20, 4
_SMR = '<site name="smr" pos="0.1 0 0.25" size="0.0191" material="smr" group="2"/>'
_MORE = ('<site name="smr_b" pos="-0.08 0.06 0.22" size="0.0191"/>'
         '<site name="smr_c" pos="0.02 -0.1 0.18" size="0.0191"/>')
_POSITIONS = ("0.1 0 0.25", "-0.08 0.06 0.22", "0.02 -0.1 0.18")  # smr, smr_b, smr_c [m]
_CANDIDATES = candidates(geometric=True, compliances=False, frames=True)


def _kr270_with(folder, sites: str, name: str):
    path = folder / name
    path.write_text(KR270_MJCF.read_text(encoding="utf-8").replace(_SMR, sites), encoding="utf-8")
    return load_robot(path)


@pytest.fixture(scope="module")
def setting(tmp_path_factory):
    """The three-target arm, its scenario, one one-target arm and scenario per target (the
    target as the file's only ``smr``, as a model file written for one SMR at a time holds
    it), the measurements of every target at each pose and each row's group of poses."""
    folder = tmp_path_factory.mktemp("three")
    robot = _kr270_with(folder, _SMR + _MORE, "kr270_three.xml")
    tracked = dataclasses.replace(get_scenario("geometric"), parameters=_CANDIDATES,
                                  minimal_set=True, sigma_mm=SIGMA_MM,
                                  tracker=TrackerSpec(frame="tracker"))
    joint = resolve(tracked, robot)
    single = [resolve(tracked, _kr270_with(folder, _SMR.replace('"0.1 0 0.25"', f'"{position}"'),
                                           f"kr270_{target}.xml"))
              for target, position in zip(robot.targets, _POSITIONS, strict=True)]
    rng = np.random.default_rng(8)
    geometric = robot.parameter_set("geometric")
    std = np.where(np.array(geometric.units) == "mm", 0.5, 2e-4)
    simulated = SimulatedRobot(TrueRobot(Deviation(geometric, std * rng.standard_normal(
        len(geometric))), np.zeros(robot.n_joints)), robot)
    placement = TrackerPlacement.draw(rng, joint.tracker, TruthSpec(
        deviating="", registration_std_mm=10.0, registration_std_rad=float(np.deg2rad(0.5))))
    tracker = LaserTracker.for_scenario(joint, placement)
    plan = PoseSet.unloaded(robot.random_configurations(rng, POSES)).each_target(range(3))
    table = tracker.measure(simulated, plan, rng)
    group = np.repeat(np.arange(POSES) * GROUPS // POSES, 3).astype(str)  # whole poses
    return robot, joint, single, table, group


def test_the_joint_fit_identifies_fewer_combinations_than_three_one_target_fits(setting):
    robot, joint, single, _, _ = setting
    sizes = [len(s.parameters) for s in single]
    assert len(set(sizes)) == 1 and sizes[0] < len(joint.parameters) < sum(sizes)
    # one chain and one registration in the joint fit: the one-target sets differ only in the
    # target's own coordinates
    shared = [set(n for n in s.parameters.names if not n.startswith("smr")) for s in single]
    assert shared[0] == shared[1] == shared[2] and shared[0] <= set(joint.parameters.names)


def test_the_joint_fit_predicts_held_out_poses_no_worse_than_one_target_fits(setting):
    robot, joint, single, table, group = setting
    pooled = cross_validate(table, joint, Folds.of_blocks(group, "group")).pooled
    separate = []
    for target, scenario in zip(robot.targets, single, strict=True):
        rows = (table["target"] == target).to_numpy()
        one = table[rows].drop(columns="target").reset_index(drop=True)  # the file's smr
        check = cross_validate(one, scenario, Folds.of_blocks(group[rows], "group"))
        assert not check.unfitted
        separate.append(check.pooled.distances_mm)
    separate_rms = float(np.sqrt(np.mean(np.square(np.concatenate(separate)))))  # as rms_mm
    print(f"held-out RMS: joint {pooled.rms_mm:.4f} mm, one-target fits {separate_rms:.4f} mm")
    assert pooled.rms_mm <= separate_rms
    # the joint check is a fit to the noise, not a failed one: its error is what it predicts
    lower, upper = pooled.interval
    assert lower <= pooled.normalised_rms <= upper
