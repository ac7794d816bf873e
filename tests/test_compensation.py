"""compensate: the controller angles that put the calibrated robot on targets, against the truth.

References: finite differences of the identified model's prediction (the joint Jacobian); scipy's
SLSQP on the same prediction (the nearest configuration to the seed); the estimator's plain chain
(the nominal positions of joint targets); MuJoCo's weighed, compliant truth read by its misplaced
tracker, noise-free (where the compensated and the nominal commands really put the SMR); the
distribution of the RMS error that the identified covariance Σ implies (a weighted sum of χ²₁,
drawn); the commands' exit statuses and messages.

The truth's error at compensated commands q_i is, to first order, e_i = J_i (X − X̂) with J_i =
dp/dX at q_i: one parameter error shared by every target, so the RMS over N targets is not a χ²
of 3N degrees of freedom. With X − X̂ ~ N(0, Σ), RMS² = zᵀ Σ^½ M Σ^½ z / N, M = Σ_i J_iᵀ J_i and
z standard normal: Σ_k μ_k z_k², μ the eigenvalues of Σ^½ M Σ^½ / N, whose mean is the mean of
trace(J_i Σ J_iᵀ) over the targets (the std columns the command writes).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from kr270 import on_kr270

from testbed.__main__ import main as run_testbed
from testbed.estimator.compensation import JointModel, compensate, nominal_from_home
from testbed.estimator.identification import identify
from testbed.estimator.identified_model import IdentifiedModel
from testbed.estimator.identified_model_file import read_identified_model, write_identified_model
from testbed.estimator.serial_chain import SerialChain
from testbed.pose_set import POSITION_COLUMNS, PoseSet
from testbed.robot.robot_model import ASSETS_DIR
from testbed.robot.wrench import Wrench
from testbed.truth.laser_tracker import LaserTracker
from testbed.truth.simulated_robot import SimulatedRobot
from testbed.truth.true_robot import TrueRobot

EXAMPLE = Path(__file__).resolve().parents[1] / "results" / "example-cell"
TARGETS = 500  # the 1,000 of the issue, over 20 truths each, in the report of the branch
PLAN_POSES = 40
MARGIN_RAD = np.deg2rad(10.0)  # joint targets this far inside the limits: the commands stay inside
TAIL = 0.005  # each side of the RMS interval


def _poses(robot, n: int, rng, margin: float = 0.0, max_force_N: float = 2650.0) -> PoseSet:
    """n configurations uniform in the joint box shrunk by ``margin``, each pulled down by a
    vertical force up to ``max_force_N`` (no torque on the vertical first axis)."""
    q = rng.uniform(robot.lower_rad + margin, robot.upper_rad - margin, (n, robot.n_joints))
    return PoseSet(q, Wrench.vertical(-rng.uniform(0.0, max_force_N, n)))


def _run(capsys, *argv) -> tuple[int, str]:
    status = run_testbed(["compensate", *map(str, argv)])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return status, err


def test_the_joint_jacobian_is_the_finite_difference_of_the_identified_prediction(robot):
    """The weighed cell model, loaded poses, both frames: dp/dq to 1e-9 relative."""
    identified = read_identified_model(EXAMPLE / "identified.csv")
    poses = _poses(robot, 6, np.random.default_rng(4))
    step = 1e-6
    for frame in ("tracker", "base"):
        joints = JointModel(identified, frame)
        positions, jacobian = joints.with_jacobian(poses.q_rad, poses)
        np.testing.assert_array_equal(positions, identified.predict_mm(poses, frame))
        columns = []
        for j in range(robot.n_joints):
            shift = step * np.eye(robot.n_joints)[j]
            up, down = (identified.predict_mm(PoseSet(poses.q_rad + s, poses.wrench), frame)
                        for s in (shift, -shift))
            columns.append((up - down) / (2 * step))
        np.testing.assert_allclose(jacobian, np.stack(columns, axis=-1), rtol=0,
                                   atol=1e-9 * np.abs(jacobian).max())


def test_the_compensation_is_the_configuration_nearest_to_the_seed_as_slsqp_finds_it(robot):
    """min ‖q − q_s‖ subject to p(X̂; q, w) = t by scipy's SLSQP on the identified model's
    predict, from the nominal joint targets of the weighed cell
    model in the tracker's frame under loads: the same configurations to 1e-8 rad."""
    import scipy.optimize

    identified = read_identified_model(EXAMPLE / "identified.csv")
    rng = np.random.default_rng(9)
    seeds = _poses(robot, 5, rng, margin=0.2, max_force_N=2000.0)
    joints = JointModel(identified, "tracker")
    targets = joints.nominal(seeds)
    solution = compensate(joints, targets, seeds)
    assert solution.reached.all()
    for row in range(len(seeds)):
        pose = seeds.rows([row])
        seed = pose.q_rad[0]

        def miss(q, pose=pose, row=row):
            return identified.predict_mm(PoseSet(q[None], pose.wrench), "tracker")[0] - targets[row]

        def miss_jacobian(q, pose=pose):  # checked against finite differences above
            return joints.with_jacobian(q[None], pose)[1][0]

        nearest = scipy.optimize.minimize(
            lambda q, seed=seed: np.sum((q - seed) ** 2), seed, method="SLSQP",
            jac=lambda q, seed=seed: 2 * (q - seed),
            constraints=[{"type": "eq", "fun": miss, "jac": miss_jacobian}],
            options={"ftol": 1e-12, "maxiter": 200})
        assert nearest.success and np.linalg.norm(miss(nearest.x)) < 1e-6
        np.testing.assert_allclose(solution.q_rad[row], nearest.x, rtol=0, atol=1e-8)


@pytest.fixture(scope="module", params=["cell", "combined"])
def calibrated(request, tmp_path_factory, robot):
    """A truth of the scenario drawn, measured at a random loaded plan with the tracker's noise,
    identified and written as identified.csv: the cell (gravity and the compensator, 22
    parameters, the tracker's frame, its range-dependent noise) and combined (14 parameters, the
    base frame, weightless)."""
    scenario = on_kr270(request.param)
    rng = np.random.default_rng(2026)
    truth = TrueRobot.draw(rng, scenario.truth, robot, scenario.tracker)
    simulated = SimulatedRobot.with_cell_loads(truth, robot)
    tracker = LaserTracker.for_scenario(scenario, truth.tracker)
    plan = _poses(robot, PLAN_POSES, rng)
    result = identify(tracker.measure(simulated, plan, rng), scenario)
    path = tmp_path_factory.mktemp("compensation") / "identified.csv"
    write_identified_model(path, IdentifiedModel.of(result, scenario, plan))
    return path, simulated, tracker


def test_the_true_robot_lands_within_the_identified_covariance_and_far_closer_than_nominal(
        calibrated, robot, tmp_path, capsys):
    identified_csv, simulated, tracker = calibrated
    identified = read_identified_model(identified_csv)
    rng = np.random.default_rng(7)
    nominal = _poses(robot, TARGETS, rng, MARGIN_RAD, max_force_N=1000.0)
    targets_csv, commands_csv = tmp_path / "targets.csv", tmp_path / "commands.csv"
    nominal.to_frame(robot).to_csv(targets_csv, index=False)
    status, _ = _run(capsys, "--identified", identified_csv, "--targets", targets_csv,
                     "--out", commands_csv)
    assert status == 0
    commands = pd.read_csv(commands_csv)
    assert (commands["reachable"] == "yes").all()
    assert np.abs(commands[["residual_x_mm", "residual_y_mm", "residual_z_mm"]]).max().max() < 1e-6

    # the targets: where the nominal chain puts the SMR, in the model's frame at its nominal place
    targets = commands[list(POSITION_COLUMNS)].to_numpy()
    chain = SerialChain.from_robot(robot)
    np.testing.assert_allclose(targets, identified.frame.from_base(chain.position(nominal.q_rad)),
                               rtol=0, atol=1e-9)
    q = robot.from_controller(robot.from_table_units(commands[list(robot.joint_columns)].to_numpy()))
    driven = PoseSet(q, nominal.wrench)
    assert np.max(np.abs(robot.to_table_units(q - nominal.q_rad))) < 20.0  # deg: a correction

    def lands(experiments: PoseSet) -> np.ndarray:  # the truth's SMR as its tracker reads it
        return tracker.in_own_frame(simulated.smr_positions_mm(experiments))

    rms = np.sqrt(np.mean(np.sum((lands(driven) - targets) ** 2, axis=1)))
    rms_nominal = np.sqrt(np.mean(np.sum((lands(nominal) - targets) ** 2, axis=1)))

    _, jacobian = identified.model.predict_with_jacobian(identified.estimate, q, nominal.wrench)
    covariance = identified.covariance_matrix
    lam, vectors = np.linalg.eigh(covariance)
    root = vectors * np.sqrt(np.clip(lam, 0, None)) @ vectors.T
    information = np.einsum("nip,niq->pq", jacobian, jacobian) / TARGETS
    weights = np.clip(np.linalg.eigvalsh(root @ information @ root), 0, None)
    predicted = np.sqrt(weights.sum())
    written = commands[["std_x_mm", "std_y_mm", "std_z_mm"]].to_numpy()
    assert np.sqrt(np.mean(np.sum(written**2, axis=1))) == pytest.approx(predicted, rel=1e-9)
    draws = np.sqrt(np.random.default_rng(1).standard_normal((200_000, weights.size)) ** 2 @ weights)
    low, high = np.quantile(draws, [TAIL, 1 - TAIL])
    print(f"\ncompensated RMS {rms:.4g} mm, predicted {predicted:.4g} mm, 99 % interval "
          f"[{low:.4g}, {high:.4g}] mm; nominal RMS {rms_nominal:.4g} mm, "
          f"{rms_nominal / rms:.0f} times farther")
    assert low < rms < high
    assert rms_nominal > 50 * rms

    # the same targets as positions, the joint targets as seed columns: the same commands
    some = commands.iloc[:50]
    positions = nominal.rows(np.arange(50)).to_frame(robot)
    for column in POSITION_COLUMNS:
        positions[column] = some[column]
    positions["frame"] = identified.frame_name
    positions.to_csv(targets_csv, index=False)
    assert _run(capsys, "--identified", identified_csv, "--targets", targets_csv,
                "--out", commands_csv)[0] == 0
    again = pd.read_csv(commands_csv)
    np.testing.assert_allclose(again[list(robot.joint_columns)], some[list(robot.joint_columns)],
                               rtol=0, atol=1e-9)


def _targets(path: Path, table: dict) -> Path:
    pd.DataFrame(table).to_csv(path, index=False)
    return path


def test_targets_out_of_reach_are_listed_with_their_reason_and_the_command_exits_1(
        robot, tmp_path, capsys):
    """Base-frame targets: one 20 mm from the site at home, one beyond the reach, one under the
    base (inside the reach, but no configuration within the limits puts the SMR there)."""
    identified = EXAMPLE / "identified.csv"
    model = read_identified_model(identified)
    home = PoseSet.unloaded(robot.keyframes["home"][None, :])
    near = JointModel(model, "base").nominal(home)[0] + [20.0, 0.0, 0.0]
    targets = _targets(tmp_path / "targets.csv", {
        "x_mm": [near[0], 9000.0, 0.0], "y_mm": [near[1], 0.0, 0.0],
        "z_mm": [near[2], 0.0, -1200.0], "frame": ["base"] * 3})
    out = tmp_path / "commands.csv"
    status, err = _run(capsys, "--identified", identified, "--targets", targets, "--out", out)
    assert status == 1
    assert "2 of 3 targets cannot be reached" in err and "row 2" in err and "row 3" in err
    commands = pd.read_csv(out, keep_default_na=False)
    assert commands["reachable"].tolist() == ["yes", "no", "no"]
    assert (commands.loc[1:, "q1_deg"] == "").all()
    assert "beyond the robot's reach" in commands.loc[1, "reason"]
    assert "does not reach the target to 1e-06 mm" in commands.loc[2, "reason"]
    joints = JointModel(model, "base")
    seed = nominal_from_home(joints, near[None, :], home)  # the seed without seed columns
    solved = compensate(joints, near[None, :], PoseSet.unloaded(seed.q_rad))
    np.testing.assert_allclose(float(commands.loc[0, "q1_deg"]),
                               np.rad2deg(robot.to_controller(solved.q_rad)[0, 0]), atol=1e-9)


@pytest.mark.parametrize("columns, message", [
    ({"x": [1.0], "y_mm": [0.0], "z_mm": [0.0]}, "column 'x' has no unit; write 'x_mm'"),
    ({"x_mm": [1.0], "y_mm": [0.0], "z_mm": [0.0], "speed": [1.0]}, "unknown column(s) 'speed'"),
    ({"x_mm": [1.0], "y_mm": [0.0]}, "missing z_mm: add them"),
    ({"fz_N": [-10.0]}, "no targets: give target positions"),
])
def test_malformed_targets_are_refused_with_the_fix_and_status_2(columns, message, tmp_path,
                                                                   capsys):
    targets = _targets(tmp_path / "targets.csv", columns)
    out = tmp_path / "commands.csv"
    status, err = _run(capsys, "--identified", EXAMPLE / "identified.csv", "--targets", targets,
                       "--out", out)
    assert status == 2 and message in err, err
    assert not out.exists()


def test_an_identified_model_of_another_robot_or_a_changed_file_is_refused(tmp_path, capsys):
    targets = _targets(tmp_path / "targets.csv", {"x_mm": [1.0], "y_mm": [0.0], "z_mm": [0.0]})
    out = tmp_path / "commands.csv"
    fanuc = ASSETS_DIR / "fanuc_r2000ic_165f" / "r2000ic_165f.xml"
    status, err = _run(capsys, "--identified", EXAMPLE / "identified.csv", "--targets", targets,
                       "--robot", fanuc, "--out", out)
    assert status == 2 and "was identified on another robot" in err and "drop --robot" in err
    edited = tmp_path / "identified.csv"
    text = (EXAMPLE / "identified.csv").read_text()
    edited.write_text(text.replace("setting,robot_sha256,3", "setting,robot_sha256,4"))
    status, err = _run(capsys, "--identified", edited, "--targets", targets, "--out", out)
    assert status == 2 and "changed after the identification" in err and "identify again" in err
    assert not out.exists()


FANUC = ASSETS_DIR / "fanuc_r2000ic_165f" / "r2000ic_165f.xml"


def _identified_on(robot, scenario_name: str, folder: Path, loaded: bool = True) -> Path:
    """identified.csv of a truth of the scenario drawn on the robot, measured at 40 random
    poses (vertically loaded up to the rating unless not ``loaded``) with the tracker's noise."""
    from testbed.resolution import resolve

    scenario = resolve(scenario_name, robot)
    rng = np.random.default_rng(11)
    truth = TrueRobot.draw(rng, scenario.truth, robot, scenario.tracker)
    simulated = SimulatedRobot.with_cell_loads(truth, robot)
    force = rng.uniform(0.0, robot.rated_force_N if loaded else 0.0, PLAN_POSES)
    plan = PoseSet(robot.random_configurations(rng, PLAN_POSES), Wrench.vertical(-force))
    tracker = LaserTracker.for_scenario(scenario, truth.tracker)
    result = identify(tracker.measure(simulated, plan, rng), scenario)
    path = folder / f"identified_{scenario_name}.csv"
    write_identified_model(path, IdentifiedModel.of(result, scenario, plan))
    return path


def test_the_commands_are_controller_angles_within_the_controllers_range(tmp_path, capsys):
    """The FANUC's J3 is θ3 − θ2 on its controller, range [-132°, 180°]: a target the nominal
    robot reaches at J3 = -140° from a seed at J3 = -132° is reached with J3 held at its limit,
    and the commands written are the controller's angles of the identified model's solution."""
    from testbed.robot.robot_model import load_robot

    fanuc = load_robot(FANUC)
    identified_csv = _identified_on(fanuc, "combined", tmp_path)
    identified = read_identified_model(identified_csv)
    beyond = fanuc.from_controller(np.deg2rad([[20.0, 70.0, -140.0, 10.0, 40.0, 0.0]]))
    assert np.all((beyond >= fanuc.lower_rad) & (beyond <= fanuc.upper_rad))  # in the box …
    assert not fanuc.within_controller_range(beyond)[0]  # … outside the controller's range
    target = JointModel(identified, "base").nominal(PoseSet.unloaded(beyond))[0]
    table = {"q1_deg": [20.0], "q2_deg": [70.0], "q3_deg": [-132.0], "q4_deg": [10.0],
             "q5_deg": [40.0], "q6_deg": [0.0], "x_mm": [target[0]], "y_mm": [target[1]],
             "z_mm": [target[2]]}
    out = tmp_path / "commands.csv"
    status, _ = _run(capsys, "--identified", identified_csv, "--targets",
                     _targets(tmp_path / "targets.csv", table), "--robot", FANUC, "--out", out)
    assert status == 0
    commands = pd.read_csv(out)
    controller = commands[list(fanuc.joint_columns)].to_numpy()
    assert -132.0 - 1e-9 <= controller[0, 2] < -131.9  # held at the controller's limit
    q = fanuc.from_controller(fanuc.from_table_units(controller))
    assert not np.allclose(fanuc.to_table_units(q)[0, 2], controller[0, 2])  # the coupling
    reached = identified.predict_mm(PoseSet.unloaded(q), "base")
    assert np.linalg.norm(reached - target) < 1e-6


def test_loaded_targets_of_a_rigid_model_and_a_tracker_frame_it_has_not_are_refused(
        robot, tmp_path, capsys):
    identified_csv = _identified_on(robot, "geometric", tmp_path, loaded=False)
    home = np.rad2deg(robot.keyframes["home"])
    joints = {column: [value] for column, value in zip(robot.joint_columns, home, strict=True)}
    out = tmp_path / "commands.csv"
    loaded = _targets(tmp_path / "loaded.csv", {**joints, "fz_N": [-500.0]})
    status, err = _run(capsys, "--identified", identified_csv, "--targets", loaded, "--out", out)
    assert status == 2 and "no joint compliance" in err and "drop the load columns" in err
    status, err = _run(capsys, "--identified", identified_csv, "--targets",
                       _targets(tmp_path / "joints.csv", joints), "--frame", "tracker",
                       "--out", out)
    assert status == 2 and "no tracker frame" in err
    assert not out.exists()
