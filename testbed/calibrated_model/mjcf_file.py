"""The calibrated robot as an MJCF file, and a scene beside it with the tracker where it was found.

The robot's own file is edited, not regenerated: its comments, default classes, visuals,
collision geoms, inertials, keyframes and ``testbed:`` statements stay as they are, and only the
elements the identification changed get new attributes, written with every digit (``repr``;
MuJoCo's own XML writer rounds to six): the moved bodies' ``pos`` and ``quat``, the moved target
sites' ``pos``, the position actuators' ``kp`` (the identified joint stiffness), the
compensator joint's ``stiffness`` and ``springref``, the tool body's ``<inertial>`` (the
calibration tool's mass), every body's ``<inertial>`` where the identified masses scale them,
``<option gravity>``, and the statements the testbed reads: the joint
stiffness as ``testbed:stiffness_Nm_per_rad`` (inf for a rigid joint, which the testbed's static
solve holds at its command; its actuator keeps the file's gain, a servo, for a MuJoCo simulation)
and the compensator's law on the file's joint coordinate. A comment at the top says what was
applied, and that the file's joint values are the model's angles, not the controller's.

Before anything is written the edited text is compiled and compared with the calibrated
specification (:mod:`~testbed.calibrated_model.calibrated_robot`): a file that would not load as
the calibrated robot is an error, never a result.

The scene (``<stem>_scene.xml``) is the robot's own ``scene.xml`` where the robot has one (its
floor, lights and camera), including the calibrated file instead, with a body ``tracker`` (and a
site of the same name) at the tracker frame's identified placement in the base frame: a point's
coordinates in that body's frame are what the tracker reads.
"""

from __future__ import annotations

import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

from testbed.atomic import write_text
from testbed.calibrated_model.calibrated_robot import MM_PER_M, CalibratedRobot
from testbed.calibrated_model.provenance import provenance_lines
from testbed.errors import ModelFileError

_ORIENTATIONS = ("quat", "euler", "axisangle", "xyaxes", "zaxes")
_ACTUATOR_TAGS = ("general", "motor", "position", "velocity", "intvelocity", "damper", "cylinder",
                  "muscle", "adhesion", "plugin")
_STIFFNESS_NUMERIC = "testbed:stiffness_Nm_per_rad"
_KP_IS_STIFFNESS_TEXT = "testbed:kp_is_stiffness"
_COMPENSATOR_NUMERIC = "testbed:compensator"
_FILE_DIRS = ("assetdir", "meshdir", "texturedir")


def scene_path(out: Path) -> Path:
    """Where the scene of a calibrated file ``out`` goes: beside it, ``<stem>_scene.xml``."""
    return out.with_name(f"{out.stem}_scene.xml")


def write_mjcf(robot: CalibratedRobot, out: Path) -> Path:
    """Write the calibrated robot to ``out`` and its scene beside it, atomically; returns the
    scene's path.

    Raises:
        ModelFileError: the robot's file cannot be edited as its specification says (a body
            inside a ``<frame>``, an ``<include>``), or the edited file would not compile to the
            calibrated robot.
    """
    source = robot.robot.mjcf_path
    tree = ET.parse(source, parser=ET.XMLParser(target=ET.TreeBuilder(insert_comments=True)))
    root = tree.getroot()
    if root.find(".//include") is not None or root.find(".//frame") is not None:
        raise ModelFileError(f"{source}: the file has an <include> or a <frame>; the calibrated "
                             f"model edits the robot's own elements, so merge them into the file")
    _absolute_file_dirs(root, source.parent)
    _edit(root, robot)
    root.set("model", f"{root.get('model', source.stem)} calibrated")
    header = ET.Comment("\n" + "\n".join(f"  {line}" for line in provenance_lines(robot, "MJCF"))
                        + "\n")
    header.tail = "\n" + (root.text or "\n  ")[1:]
    root.insert(0, header)
    text = ET.tostring(root, encoding="unicode") + "\n"
    _check_compiles_to(text, robot, out)
    scene = scene_path(out)
    scene_text = _scene_text(robot, out.name)
    _check_scene_compiles(scene_text, text, out)
    write_text(out, text)
    write_text(scene, scene_text)
    return scene


def _check_scene_compiles(scene_text: str, robot_text: str, out: Path) -> None:
    """Refuse a scene that MuJoCo does not compile with the robot's text beside it."""
    with tempfile.TemporaryDirectory() as folder:
        (Path(folder) / out.name).write_text(robot_text)
        (Path(folder) / "scene.xml").write_text(scene_text)
        try:
            mujoco.MjModel.from_xml_path(str(Path(folder) / "scene.xml"))
        except ValueError as exc:
            raise ModelFileError(f"the scene of {out} does not compile: {exc}") from None


def _numbers(values) -> str:
    return " ".join(repr(float(x)) for x in np.ravel(values))


def _named(root: ET.Element, tag: str, name: str) -> ET.Element:
    for element in root.iter(tag):
        if element.get("name") == name:
            return element
    raise ModelFileError(f"the robot's file has no <{tag} name=\"{name}\"> to edit")


def _edit(root: ET.Element, robot: CalibratedRobot) -> None:
    spec, model = robot.spec, robot.robot
    for name in robot.moved_bodies:
        element, body = _named(root, "body", name), spec.body(name)
        element.set("pos", _numbers(body.pos))
        if body.alt.type == mujoco.mjtOrientation.mjORIENTATION_QUAT:
            for attribute in _ORIENTATIONS:
                element.attrib.pop(attribute, None)
            element.set("quat", _numbers(body.quat))
    for name in robot.moved_sites:
        _named(root, "site", name).set("pos", _numbers(spec.site(name).pos))
    _edit_actuators(root, robot)
    if robot.compensator is not None:
        joint = spec.joint(model.joint_names[robot.compensator.joint])
        element = _named(root, "joint", joint.name)
        element.set("stiffness", repr(float(joint.stiffness[0])))
        element.set("springref", repr(float(joint.springref)))
    _option(root).set("gravity", _numbers(robot.gravity_m_per_s2))
    _edit_scaled_inertials(root, robot)
    if robot.tool is not None:
        _edit_tool_inertial(root, robot)
    _edit_statements(root, robot)


def _edit_actuators(root: ET.Element, robot: CalibratedRobot) -> None:
    """kp = 1/k on the identified joints' position actuators; new ones where the file had none."""
    elements = [child for section in root.iter("actuator") for child in section
                if child.tag in _ACTUATOR_TAGS]
    spec, model = robot.spec, robot.robot
    for j, stiffness in enumerate(robot.stiffness_Nm_per_rad):
        if not np.isfinite(stiffness) or model.joint_names[j] in robot.added_actuators:
            continue
        index = int(model.servo_actuators[j])
        element, actuator = elements[index], spec.actuators[index]
        if element.get("name", actuator.name) != actuator.name:
            raise ModelFileError(f"actuator #{index} of the robot's file is '{element.get('name')}' "
                                 f"in its text but '{actuator.name}' compiled")
        if element.tag == "position":
            element.set("kp", repr(float(stiffness)))
        else:
            element.set("gainprm", _numbers(actuator.gainprm))
            element.set("biasprm", _numbers(actuator.biasprm))
    if robot.added_actuators:
        section = root.find("actuator")
        if section is None:
            section = ET.SubElement(root, "actuator")
        for joint in robot.added_actuators:
            j = model.joint_names.index(joint)
            ET.SubElement(section, "position", name=f"calibrated_spring_{joint}", joint=joint,
                          kp=repr(float(robot.stiffness_Nm_per_rad[j])))


def _option(root: ET.Element) -> ET.Element:
    option = root.find("option")
    if option is None:
        option = ET.Element("option")
        compiler = root.find("compiler")
        root.insert(0 if compiler is None else list(root).index(compiler) + 1, option)
    return option


def _edit_scaled_inertials(root: ET.Element, robot: CalibratedRobot) -> None:
    """The ``<inertial>`` of each body whose mass the identified ``k_mass`` scaled, as the
    calibrated specification states it (its centre kept, mass and inertia scaled)."""
    for name in robot.scaled_bodies:
        element, body = _named(root, "body", name), robot.spec.body(name)
        old = element.find("inertial")
        inertial = ET.Element("inertial", pos=_numbers(body.ipos), quat=_numbers(body.iquat),
                              mass=repr(float(body.mass)), diaginertia=_numbers(body.inertia))
        if old is not None:
            element.remove(old)
        element.insert(0, inertial)


def _edit_tool_inertial(root: ET.Element, robot: CalibratedRobot) -> None:
    """The calibration tool's point mass as the tool body's mass and centre of mass (its file's
    rotational inertia kept)."""
    name = robot.robot.tool_body
    body = _named(root, "body", name)
    inertial = body.find("inertial")
    if inertial is None:
        compiled = mujoco.MjModel.from_xml_path(str(robot.robot.mjcf_path)).body(name)
        inertial = ET.Element("inertial", quat=_numbers(compiled.iquat),
                              diaginertia=_numbers(compiled.inertia))
        body.insert(0, inertial)
    inertial.set("pos", _numbers(np.asarray(robot.tool.position_mm) / MM_PER_M))
    inertial.set("mass", repr(float(robot.tool.mass_kg)))


def _edit_statements(root: ET.Element, robot: CalibratedRobot) -> None:
    """The joint stiffness and the compensator's law as the testbed's ``<custom>`` statements."""
    custom = root.find("custom")
    if custom is None:
        custom = ET.SubElement(root, "custom")
    data = " ".join("inf" if not np.isfinite(s) else repr(float(s))
                    for s in robot.stiffness_Nm_per_rad)
    stiffness = ET.Element("numeric", name=_STIFFNESS_NUMERIC, data=data)
    children = list(custom)
    where, tail = len(children), "\n  "
    for i, element in enumerate(children):
        if element.get("name") in (_KP_IS_STIFFNESS_TEXT, _STIFFNESS_NUMERIC):
            where, tail = i, element.tail
            custom.remove(element)
            before = children[i - 1] if i else None
            if before is not None and before.tag is ET.Comment and "stiffness" in before.text:
                before.text = (" The joint stiffness of the calibrated robot: the identified one "
                               "(the header says how it is held). ")
    if where == len(children) and children:
        children[-1].tail = "\n    "
    stiffness.tail = tail
    custom.insert(where, stiffness)
    _edit_compensator(custom, robot)


def _edit_compensator(custom: ET.Element, robot: CalibratedRobot) -> None:
    """The compensator's law with its reference on the file's joint coordinate."""
    law = robot.compensator
    if law is None:
        return
    data = f"{law.joint + 1} " + _numbers([law.reference_rad, law.torque_at_reference_Nm,
                                           law.rate_Nm_per_rad, law.share])
    note = ET.Comment(" Calibrated: the law of identified.csv on this file's joint coordinate, "
                      "its reference lowered by the joint's identified zero offset (baked into "
                      "the link). ")
    for i, element in enumerate(list(custom)):
        if element.get("name") == _COMPENSATOR_NUMERIC:
            element.set("data", data)
            note.tail = element.tail if element.tail else "\n    "
            custom.insert(i, note)
            return
    ET.SubElement(custom, "numeric", name=_COMPENSATOR_NUMERIC, data=data).tail = "\n  "


def _absolute_file_dirs(root: ET.Element, folder: Path) -> None:
    """Point the compiler at the original folder's assets, so that the file loads from anywhere."""
    if not any("file" in element.attrib for element in root.iter() if element.tag != "include"):
        return
    compiler = root.find("compiler")
    if compiler is None:
        compiler = ET.Element("compiler")
        root.insert(0, compiler)
    if not any(compiler.get(name) for name in _FILE_DIRS):
        compiler.set("assetdir", str(folder))
    for name in _FILE_DIRS:
        value = compiler.get(name)
        if value and not Path(value).is_absolute():
            compiler.set(name, str((folder / value).resolve()))


def _check_compiles_to(text: str, robot: CalibratedRobot, out: Path) -> None:
    """Refuse a text that MuJoCo does not compile to the calibrated specification, bit for bit."""
    try:
        written = mujoco.MjModel.from_xml_string(text)
    except ValueError as exc:
        raise ModelFileError(f"the calibrated model for {out} does not compile: {exc}") from None
    expected = robot.compile()
    fields = ("body_pos", "body_quat", "body_mass", "body_ipos", "site_pos", "jnt_pos",
              "jnt_axis", "jnt_stiffness", "qpos_spring", "actuator_gainprm", "actuator_biasprm")
    different = [name for name in fields
                 if not np.allclose(getattr(written, name), getattr(expected, name), rtol=1e-15,
                                    atol=1e-15)]
    if not np.array_equal(written.opt.gravity, expected.opt.gravity):
        different.append("gravity")
    if different:
        raise ModelFileError(f"the calibrated model for {out} would differ from the identified "
                             f"one in {', '.join(different)}; this is a bug of the exporter")


def _scene_text(robot: CalibratedRobot, robot_file: str) -> str:
    """The scene: the robot's own scene.xml including ``robot_file``, or a plain one, with the
    tracker's identified placement."""
    source = robot.robot.mjcf_path
    original = source.parent / "scene.xml"
    root = None
    if original.is_file():
        candidate = ET.parse(original, parser=ET.XMLParser(
            target=ET.TreeBuilder(insert_comments=True))).getroot()
        includes = [e for e in candidate.iter("include") if Path(e.get("file", "")).name == source.name]
        if len(includes) == 1:
            root = candidate
            includes[0].set("file", robot_file)
            _absolute_file_dirs(root, original.parent)
    if root is None:
        root = ET.fromstring(f'<mujoco model="{source.stem} calibrated scene">\n  <include '
                             f'file="{robot_file}"/>\n  <worldbody>\n    <light pos="0 0 5" '
                             f'dir="0 0 -1" directional="true"/>\n    <geom name="floor" '
                             f'size="0 0 0.05" type="plane" rgba="0.2 0.3 0.4 1"/>\n  '
                             f'</worldbody>\n</mujoco>')
    root.set("model", f"{root.get('model', 'scene')} (calibrated)")
    worldbody = root.find("worldbody")
    if worldbody is None:
        worldbody = ET.SubElement(root, "worldbody")
    tracker = robot.tracker_in_base
    if tracker is None:
        note = ("The model was identified from base-frame measurements: it has no tracker "
                "placement to show.")
    else:
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, np.ascontiguousarray(tracker[:3, :3]).ravel())
        body = ET.SubElement(worldbody, "body", name="tracker",
                             pos=_numbers(tracker[:3, 3] / MM_PER_M), quat=_numbers(quat))
        ET.SubElement(body, "site", name="tracker", size="0.05", rgba="1 0.5 0 1")
        ET.indent(body, space="  ", level=2)
        if len(worldbody) > 1:  # the new body on a line of its own, as the ones before it
            worldbody[-2].tail = "\n    "
        body.tail = "\n  "
        note = ("The body 'tracker' is the tracker frame at its identified placement in the "
                "robot's base frame (the world here): a point's coordinates in its frame are "
                "what the tracker reads.")
    comment = ET.Comment(f"\n  The calibrated robot {robot_file} in its scene. {note}\n")
    comment.tail = "\n  "
    root.insert(0, comment)
    return ET.tostring(root, encoding="unicode") + "\n"
