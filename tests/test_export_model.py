"""The calibrated robot as a file (testbed/calibrated_model/, export-model), loaded by other engines.

Every number is checked against what does not share the exporter's code: the files are read by
MuJoCo and pinocchio themselves (MJCF and URDF, each in both), their targets' positions computed
by the engines' own kinematics and, where the model has the arm's weight, by a static equilibrium
solved here from the engines' own gravity torques (MuJoCo's ``qfrc_bias``, pinocchio's generalised
gravity) with the joint stiffness and the compensator's spring the files state; they are compared
with the identified model's predictions (:meth:`IdentifiedModel.predict_mm`) at 1,000 random poses.

The identified model is evaluated at the poses' *controller* angles (a table's joint columns, as
identified.csv's plans hold them); the files at the *model's* angles, q = C q_c + o. The FANUC's
J2/J3 coupling makes the two differ, and the test shows that the files read at the controller's
angles would be wrong.
"""

from __future__ import annotations

import dataclasses
import re

import mujoco
import numpy as np
import pandas as pd
import pinocchio as pin
import pytest
from robot_files import write_test_arm

from testbed.__main__ import main as run_testbed
from testbed.estimator.arm_weight import ArmWeight
from testbed.estimator.identified_model import IdentifiedModel
from testbed.estimator.identified_model_file import read_identified_model, write_identified_model
from testbed.pose_set import PoseSet
from testbed.robot.robot_model import ASSETS_DIR, KR270_MJCF, load_robot
from testbed.robot.wrench import Wrench

RESULTS = ASSETS_DIR.parent / "results"
FANUC = ASSETS_DIR / "fanuc_r2000ic_165f" / "r2000ic_165f.xml"
# the KR 270's SMR and two more targets beside it (tests/test_several_targets.py's)
_SMR = '<site name="smr" pos="0.1 0 0.25" size="0.0191" material="smr" group="2"/>'
_MORE = ('<site name="smr_b" pos="-0.08 0.06 0.22" size="0.0191"/>'
         '<site name="smr_c" pos="0.02 -0.1 0.18" size="0.0191"/>')
POSES = 1000
TOLERANCE_MM = 1e-6
_SETTLED_RAD = 1e-15  # the equilibrium's last step, far below what moves a target by 1e-6 mm


def _export(identified, out) -> None:
    status = run_testbed(["export-model", "--identified", str(identified), "--format",
                          "urdf" if out.suffix == ".urdf" else "mjcf", "--out", str(out)])
    assert status == 0


MASS_SCALE = 1.1  # the every-kind models' masses against the files'


def _every_kind(robot, tmp_path, seed: int):
    """identified.csv of a model holding every parameter of the robot, each deviating, in the
    tracker's frame, with the arm's weight: placements, rotations, zero offsets, the targets,
    the base's placement, every joint's compliance and its k_mass of masses ``MASS_SCALE`` times
    the file's."""
    rng = np.random.default_rng(seed)
    params = robot.parameter_set([spec.name for spec in robot.parameters.specs])
    scale = {"length": 3.0, "rotation": 2e-3, "offset": 2e-3, "frame": 5.0, "compliance": 0.0}
    values = np.array([rng.normal(0, scale[s.kind]) * (1e-3 if s.kind == "frame" and "rot" in s.name
                                                        else 1.0) for s in params.specs
                       if s.kind != "mass"] + [0.0] * len(params.masses))
    compliance = params.mask("compliance")
    values[compliance] = rng.uniform(0.2e-6, 3e-6, compliance.sum())  # 0.3 to 5 MN*m/rad
    values[params.mask("mass")] = (MASS_SCALE - 1.0) * values[compliance]  # in joint order both
    model = IdentifiedModel(robot, "every-kind", params, values, np.zeros(len(params)),
                            params.names, frame_name="tracker",
                            frame_position_mm=(3500.0, -2000.0, 1500.0),
                            frame_rotation_deg=(0.0, 0.0, 30.0), weight=ArmWeight.nominal(robot))
    path = tmp_path / f"{robot.mjcf_path.stem}-every-kind.csv"
    write_identified_model(path, model)
    return path


@pytest.fixture(scope="module")
def cases(tmp_path_factory):
    """(name, identified.csv) of the committed examples and of models deviating in every kind."""
    folder = tmp_path_factory.mktemp("every_kind")
    three = folder / "kr270_three.xml"  # the KR 270 with a tool of three targets
    three.write_text(KR270_MJCF.read_text().replace(_SMR, _SMR + _MORE))
    return {"example-cell": RESULTS / "example-cell" / "identified.csv",
            "example-combined": RESULTS / "example-combined" / "identified.csv",
            "fanuc-every-kind": _every_kind(load_robot(FANUC), folder, 2),
            "kr270-every-kind": _every_kind(load_robot(three), folder, 3),
            "test-arm-every-kind": _every_kind(load_robot(write_test_arm(folder)), folder, 4)}


@pytest.fixture(scope="module")
def exported(cases, tmp_path_factory):
    """Each case's identified model, the poses (controller angles and the files' model angles) and
    its MJCF, scene and URDF files."""
    out = {}
    for name, identified in cases.items():
        folder = tmp_path_factory.mktemp(name)
        model = read_identified_model(identified)
        robot = model.robot
        rng = np.random.default_rng(7)
        table = PoseSet.unloaded(robot.random_configurations(rng, POSES)).to_frame(robot)
        experiments = PoseSet.from_frame(table, robot)  # the identified model's input
        q_controller = robot.from_table_units(table[list(robot.joint_columns)].to_numpy())
        q_file = robot.from_controller(q_controller)  # the files' joint values: the model's
        mjcf, urdf = folder / "calibrated.xml", folder / "calibrated.urdf"
        _export(identified, mjcf)
        _export(identified, urdf)
        out[name] = dict(model=_held_rigid(model), experiments=experiments, q_controller=q_controller,
                         q_file=q_file, mjcf=mjcf, scene=folder / "calibrated_scene.xml",
                         urdf=urdf)
    return out


def _held_rigid(model):
    """The identified model as the files hold it: a compliance estimated at or below 0 (within 3
    standard errors: the exporter refuses it farther) is a rigid joint, compliance 0."""
    compliance = np.array([spec.kind == "compliance" for spec in model.parameters.specs])
    rigid = compliance & (model.estimate <= 0)
    return dataclasses.replace(model, estimate=np.where(rigid, 0.0, model.estimate))


def _predicted(case, frame, weight=True):
    """The identified model's positions of every target, {target: (m, 3)} [mm] (each asked once
    per case: the tests share them)."""
    key = ("predicted", frame, weight)
    if key not in case:
        model = case["model"]
        if not weight:  # unloaded rows sag under the weight alone: springs at 0 stand rigid
            statics = np.isin([spec.kind for spec in model.parameters.specs],
                              ("compliance", "mass"))
            model = dataclasses.replace(model, estimate=np.where(statics, 0.0, model.estimate))
        experiments, case[key] = case["experiments"], {}
        for t, target in enumerate(model.robot.targets):
            rows = PoseSet(experiments.q_rad, Wrench.from_array(np.zeros((len(experiments), 6))),
                           np.full(len(experiments), t))
            case[key][target] = model.predict_mm(rows, frame=frame)
    return case[key]


def _mujoco_positions(path, q, targets, statics: bool, frame_body: str | None = None,
                      is_site: bool = True):
    """Targets by MuJoCo from a file, {target: (m, 3)} [mm]: at the joint values, or where the
    position actuators (ctrl = q), the joint springs and gravity balance (a fixed point on
    MuJoCo's own forces, joints the file states rigid held at their command)."""
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    stiffness = np.inf * np.ones(model.nq)
    servo = -np.ones(model.nq, dtype=int)
    if statics:
        stiffness = np.array(model.numeric("testbed:stiffness_Nm_per_rad").data)
        for a in range(model.nu):
            servo[model.jnt_qposadr[model.actuator_trnid[a, 0]]] = a
    soft = np.isfinite(stiffness)
    out = {target: np.empty((len(q), 3)) for target in targets}
    for i, command in enumerate(q):
        data.qpos[:] = command
        data.ctrl[servo[soft]] = command[soft]
        for _ in range(100 if statics and soft.any() else 0):
            mujoco.mj_forward(model, data)
            force = data.qfrc_actuator + data.qfrc_passive - data.qfrc_bias
            step = force[soft] / model.actuator_gainprm[servo[soft], 0]
            data.qpos[soft] += step
            if np.max(np.abs(step)) < _SETTLED_RAD:
                break
        else:
            assert not (statics and soft.any()), "the statics did not settle"
        mujoco.mj_kinematics(model, data)
        origin, axes = np.zeros(3), np.eye(3)
        if frame_body is not None:
            origin, axes = data.body(frame_body).xpos, data.body(frame_body).xmat.reshape(3, 3)
        for target in targets:
            where = data.site(target).xpos if is_site else data.body(target).xpos
            out[target][i] = 1000.0 * axes.T @ (where - origin)
    return out


def _mujoco_loaded(path, q, target_names, wrench):
    """Each row's target by MuJoCo where the springs balance gravity and the row's wrench on its
    target (force [N] and moment [N*m], base frame, through ``mj_applyFT``), shape (m, 3) [mm]."""
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    stiffness = np.array(model.numeric("testbed:stiffness_Nm_per_rad").data)
    servo = np.array([np.flatnonzero(model.actuator_trnid[:, 0] == j)[0] for j in range(model.nq)])
    soft = np.isfinite(stiffness)
    applied, out = np.zeros(model.nv), np.empty((len(q), 3))
    for i, (command, name) in enumerate(zip(q, target_names, strict=True)):
        site = model.site(name)
        data.qpos[:], data.ctrl[servo] = command, command
        for _ in range(100):
            mujoco.mj_forward(model, data)
            applied[:] = 0.0
            mujoco.mj_applyFT(model, data, wrench[i, :3], wrench[i, 3:], data.site(name).xpos,
                              int(site.bodyid[0]), applied)
            force = data.qfrc_actuator + data.qfrc_passive - data.qfrc_bias + applied
            step = force[soft] / model.actuator_gainprm[servo[soft], 0]
            data.qpos[soft] += step
            if np.max(np.abs(step)) < _SETTLED_RAD:
                break
        else:
            raise AssertionError("the statics did not settle")
        mujoco.mj_kinematics(model, data)
        out[i] = 1000.0 * data.site(name).xpos
    return out


def _urdf_statements(text: str):
    """The joint stiffness (per joint, in order) and the compensator the URDF's comments state."""
    stiffness = [float(s) for s in re.findall(r"<!-- testbed:stiffness_Nm_per_rad (\S+)", text)]
    law = re.search(r"on (\S+), a torsion spring applying (\S+) \+ (\S+) \(q - (\S+)\)", text)
    return np.array(stiffness), law


def _pinocchio_positions(model, q, targets, frame: str | None = None, statics=None):
    """Targets by pinocchio, {target: (m, 3)} [mm]; ``statics`` = (stiffness, compensator joint,
    torque at reference, rate, reference, gravity): the equilibrium of the springs and the
    engine's generalised gravity."""
    data = model.createData()
    out = {target: np.empty((len(q), 3)) for target in targets}
    for i, command in enumerate(q):
        qe = command.copy()
        if statics is not None:
            stiffness, joint, torque, rate, reference = statics
            soft = np.isfinite(stiffness)
            for _ in range(100):
                spring = np.zeros(model.nv)
                if joint is not None:
                    spring[joint] = torque + rate * (qe[joint] - reference)
                gravity = pin.computeGeneralizedGravity(model, data, qe)
                new = command + np.where(soft, (spring - gravity) / stiffness, 0.0)
                step, qe = np.max(np.abs(new - qe)), new
                if step < _SETTLED_RAD:
                    break
            else:
                raise AssertionError("the statics did not settle")
        pin.framesForwardKinematics(model, data, qe)
        base = pin.SE3.Identity() if frame is None else data.oMf[model.getFrameId(frame)]
        for target in targets:
            out[target][i] = 1000.0 * base.actInv(data.oMf[model.getFrameId(target)]).translation
    return out


def _worst(got, expected) -> float:
    return max(float(np.max(np.abs(got[t] - expected[t]))) for t in expected)


CASES = ("example-cell", "example-combined", "kr270-every-kind", "fanuc-every-kind",
         "test-arm-every-kind")


@pytest.mark.parametrize("name", CASES)
def test_the_mjcf_in_mujoco_puts_the_targets_where_the_identified_model_does(exported, name):
    case = exported[name]
    model, q = case["model"], case["q_file"]
    targets = model.robot.targets
    rigid = _predicted(case, "base", weight=False)
    assert _worst(_mujoco_positions(case["mjcf"], q, targets, statics=False), rigid) < TOLERANCE_MM
    weighed = _predicted(case, "base")
    assert _worst(_mujoco_positions(case["mjcf"], q, targets, statics=True), weighed) < TOLERANCE_MM
    if model.weight is not None:  # the weight moves the targets: the statics are not idle
        assert _worst(rigid, weighed) > 0.05
    if model.frame_name == "tracker":  # the scene's tracker reads what the model predicts
        seen = _mujoco_positions(case["scene"], q, targets, statics=False, frame_body="tracker")
        assert _worst(seen, _predicted(case, "tracker", weight=False)) < TOLERANCE_MM


@pytest.mark.parametrize("name", CASES)
def test_the_mjcf_in_mujoco_yields_under_loads_as_the_identified_model_does(exported, name):
    """A wrench on each row's target (each target in turn), the springs answering it and the
    weight: the joints the compliances soften deflect as the identified model says."""
    case = exported[name]
    model, q = case["model"], case["q_file"]
    rng = np.random.default_rng(11)
    targets = np.arange(POSES) % len(model.robot.targets)
    force = model.robot.rated_force_N or 100.0
    wrench = np.hstack([rng.uniform(-force, force, (POSES, 3)),
                        rng.uniform(-0.1 * force, 0.1 * force, (POSES, 3)) * 0.1])
    loaded = PoseSet(case["experiments"].q_rad, Wrench.from_array(wrench), targets)
    expected = model.predict_mm(loaded, frame="base")
    got = _mujoco_loaded(case["mjcf"], q, [model.robot.targets[t] for t in targets], wrench)
    assert np.max(np.abs(got - expected)) < TOLERANCE_MM
    unloaded = PoseSet(loaded.q_rad, Wrench.from_array(np.zeros_like(wrench)), targets)
    assert np.max(np.abs(model.predict_mm(unloaded, frame="base") - expected)) > 0.1  # it yields


@pytest.mark.parametrize("name", CASES)
def test_the_mjcf_and_the_urdf_in_pinocchio_put_the_targets_where_the_identified_model_does(
        exported, name):
    case = exported[name]
    model, q = case["model"], case["q_file"]
    targets = model.robot.targets
    rigid = _predicted(case, "base", weight=False)
    from_mjcf = pin.buildModelFromMJCF(str(case["mjcf"]))
    assert _worst(_pinocchio_positions(from_mjcf, q, targets), rigid) < TOLERANCE_MM
    from_urdf = pin.buildModelFromUrdf(str(case["urdf"]))
    assert _worst(_pinocchio_positions(from_urdf, q, targets), rigid) < TOLERANCE_MM
    stiffness, law = _urdf_statements(case["urdf"].read_text())
    assert stiffness.shape == (model.robot.n_joints,)
    stated = re.search(r"Weight: gravity \[(\S+), (\S+), (\S+)\]", case["urdf"].read_text())
    gravity = np.zeros(3) if stated is None else np.array([float(g) for g in stated.groups()])
    assert (stated is None) == (model.weight is None)
    from_urdf.gravity.linear = gravity
    statics = (stiffness, None, 0.0, 0.0, 0.0)
    assert (law is not None) == (model.weight is not None and model.weight.compensator is not None)
    if law is not None:
        statics = (stiffness, model.robot.joint_names.index(law[1]), float(law[2]),
                   float(law[3]), float(law[4]))
    weighed = _predicted(case, "base")
    assert _worst(_pinocchio_positions(from_urdf, q, targets, statics=statics),
                  weighed) < TOLERANCE_MM
    if model.frame_name == "tracker":
        seen = _pinocchio_positions(from_urdf, q, targets, frame="tracker", statics=statics)
        assert _worst(seen, _predicted(case, "tracker")) < TOLERANCE_MM


@pytest.mark.parametrize("name", CASES)
def test_mujoco_loads_the_urdf_as_the_calibrated_robot(exported, name):
    case = exported[name]
    model = case["model"]
    got = _mujoco_positions(case["urdf"], case["q_file"], model.robot.targets, statics=False,
                            is_site=False)
    assert _worst(got, _predicted(case, "base", weight=False)) < TOLERANCE_MM


def test_the_files_take_the_models_angles_not_the_controllers(exported):
    """The FANUC's controller shows J3 from the horizontal: the files read at the controller's
    angles put the SMR metres off, and the files say which angles they take."""
    case = exported["fanuc-every-kind"]
    assert case["model"].robot.controller is not None
    assert not np.allclose(case["q_controller"], case["q_file"])
    wrong = _mujoco_positions(case["mjcf"], case["q_controller"], ("smr",), statics=False)
    rigid = _predicted(case, "base", weight=False)
    assert np.max(np.abs(wrong["smr"] - rigid["smr"])) > 100.0
    for path in (case["mjcf"], case["urdf"]):
        assert "JOINT VALUES ARE THE MODEL'S ANGLES, NOT THE CONTROLLER'S" in path.read_text()
        assert "q = C q_c + o" in path.read_text()


def test_the_mjcf_states_the_identified_stiffness_the_testbed_reads(exported):
    case = exported["example-cell"]
    model = case["model"]
    read = load_robot(case["mjcf"])
    expected = np.full(model.robot.n_joints, np.inf)
    for spec, value in zip(model.parameters.specs, model.estimate, strict=True):
        if spec.kind == "compliance":
            expected[spec.index] = 1.0 / value
    assert np.array_equal(read.stiffness_Nm_per_rad, expected)
    assert np.isinf(expected[0])  # k1 was not identified: a1 is rigid


def _refusal(argv, capsys) -> str:
    status = run_testbed(argv)
    err = capsys.readouterr().err
    assert status == 2, err
    assert "Traceback" not in err
    return err


def test_an_identified_model_of_a_changed_model_file_is_refused(tmp_path, capsys):
    edited = tmp_path / "identified.csv"
    text = (RESULTS / "example-cell" / "identified.csv").read_text()
    edited.write_text(re.sub(r"robot_sha256,[0-9a-f]{64}", "robot_sha256," + "0" * 64, text))
    out = tmp_path / "calibrated.xml"
    err = _refusal(["export-model", "--identified", str(edited), "--format", "mjcf", "--out",
                    str(out)], capsys)
    assert "SHA-256 differs" in err and "identify again" in err
    assert not out.exists()


def test_an_identified_model_of_another_robot_is_refused(tmp_path, capsys):
    edited = tmp_path / "identified.csv"
    sha = __import__("hashlib").sha256(FANUC.read_bytes()).hexdigest()
    text = (RESULTS / "example-cell" / "identified.csv").read_text()
    text = re.sub(r"robot_sha256,[0-9a-f]{64}", f"robot_sha256,{sha}", text)
    edited.write_text(text.replace("setting,robot,,", "setting,robot,assets/fanuc_r2000ic_165f/"
                                   "r2000ic_165f.xml,"))
    err = _refusal(["export-model", "--identified", str(edited), "--format", "urdf", "--out",
                    str(tmp_path / "calibrated.urdf")], capsys)
    assert "is not a parameter of r2000ic_165f.xml" in err


def test_an_unknown_format_is_refused_with_the_formats(tmp_path, capsys):
    err = _refusal(["export-model", "--identified", str(RESULTS / "example-cell" /
                                                         "identified.csv"),
                    "--format", "sdf", "--out", str(tmp_path / "calibrated.sdf")], capsys)
    assert "invalid choice: 'sdf'" in err and "'mjcf', 'urdf'" in err


_CUBE_OBJ = "".join(f"v {x} {y} {z}\n" for z in (-0.05, 0.05) for x, y in
                    ((-0.05, -0.05), (0.05, -0.05), (0.05, 0.05), (-0.05, 0.05)))
_CUBE_OBJ += "".join(f"f {a} {b} {c}\n" for a, b, c in
                     ((1, 3, 2), (1, 4, 3), (5, 6, 7), (5, 7, 8), (1, 2, 6), (1, 6, 5), (2, 3, 7),
                      (2, 7, 6), (3, 4, 8), (3, 8, 7), (4, 1, 5), (4, 5, 8)))


def test_a_mesh_goes_into_the_mjcf_but_is_refused_by_the_urdf_before_anything_is_written(
        tmp_path, capsys):
    """A user's robot file with a mesh in a folder of its own: the calibrated MJCF, written
    elsewhere, still finds it; the URDF export refuses it with the fix."""
    robot_folder, out_folder = tmp_path / "robot", tmp_path / "calibrated"
    (robot_folder / "meshes").mkdir(parents=True)
    (robot_folder / "meshes" / "cube.obj").write_text(_CUBE_OBJ)
    text = KR270_MJCF.read_text()
    text = text.replace('autolimits="true"/>', 'autolimits="true" meshdir="meshes"/>', 1)
    text = text.replace("<asset>", '<asset>\n    <mesh name="cube" file="cube.obj"/>', 1)
    text = text.replace('<body name="link_1"', '<geom name="cover" type="mesh" mesh="cube" '
                        'contype="0" conaffinity="0"/>\n    <body name="link_1"', 1)
    robot_file = robot_folder / "kr270_mesh.xml"
    robot_file.write_text(text)
    robot = load_robot(robot_file)
    params = robot.parameter_set("paper9")
    model = IdentifiedModel(robot, "geometric", params, np.full(len(params), 1e-3),
                            np.zeros(len(params)), params.names)
    identified = robot_folder / "identified.csv"
    write_identified_model(identified, model)
    out = out_folder / "calibrated.urdf"
    err = _refusal(["export-model", "--identified", str(identified), "--format", "urdf", "--out",
                    str(out)], capsys)
    assert "geom 'cover' is a mesh" in err and "--format mjcf" in err
    assert not out.exists()
    _export(identified, out_folder / "calibrated.xml")
    scene = mujoco.MjModel.from_xml_path(str(out_folder / "calibrated_scene.xml"))
    assert scene.nmesh == 1 and scene.mesh_vertnum[0] == 8


def test_an_out_file_of_another_format_is_refused(tmp_path, capsys):
    err = _refusal(["export-model", "--identified", str(RESULTS / "example-cell" /
                                                         "identified.csv"),
                    "--format", "urdf", "--out", str(tmp_path / "calibrated.xml")], capsys)
    assert "a urdf file ends in .urdf; name it calibrated.urdf" in err


def test_a_compliance_below_zero_within_its_errors_is_held_rigid_and_said_so(tmp_path, capsys):
    """The committed combined example identifies k6 = -2.3e-5 ± 2.0e-5 rad/(N*m): the file holds
    joint 6 rigid, and the command and the header say so; 4 standard errors below 0 is refused."""
    identified = RESULTS / "example-combined" / "identified.csv"
    model = read_identified_model(identified)
    k6 = model.parameters.names.index("k6")
    assert model.estimate[k6] < 0 < model.estimate[k6] + 3 * model.std[k6]  # the case in point
    out = tmp_path / "combined.xml"
    assert run_testbed(["export-model", "--identified", str(identified), "--format", "mjcf",
                        "--out", str(out)]) == 0
    said = capsys.readouterr().out
    assert "note: k6 = " in said and "held rigid" in said
    assert "k6 = " in out.read_text() and "held rigid" in out.read_text()
    table = pd.read_csv(identified, dtype=str, keep_default_na=False)
    row = (table["kind"] == "parameter") & (table["name"] == "k6")
    table.loc[row, "value"] = repr(float(-4 * model.std[k6]))
    table.to_csv(tmp_path / "far.csv", index=False)
    status = run_testbed(["export-model", "--identified", str(tmp_path / "far.csv"), "--format",
                          "mjcf", "--out", str(tmp_path / "far.xml")])
    err = capsys.readouterr().err
    assert status == 2 and "negative by more than 3 standard errors" in err
    assert not (tmp_path / "far.xml").exists()

