"""Reading a serial arm from an MJCF file in menagerie's conventions, or refusing it, at load time.

Each function derives one aspect of the robot from MuJoCo's compiled model and raises
:class:`~testbed.errors.ModelFileError` naming the file and what to change when the file does not
describe what the testbed can calibrate:

- the joint chain, in body order (never by name): hinge and slide joints only, one per body, each
  body with a joint the only such descendant of the previous one (a branching tree is refused);
- the joint limits ([rad] for hinges, [m] for slides; an unlimited hinge gets ±π, an unlimited
  slide is refused);
- the joint stiffness, where the file states it (:func:`joint_stiffness`): the numbers of the
  ``<numeric>`` ``testbed:stiffness_Nm_per_rad``, or the gains kp of the position actuators when
  the text ``testbed:kp_is_stiffness`` is ``true`` (a joint without one is then *rigid*,
  stiffness inf: the static solve holds it exactly at its command). An actuator's kp is a
  controller gain unless the file says so (menagerie's UR5e and Panda servos: 2000 and 500
  N*m/rad, about 1000 times softer than the joints); without a statement the stiffness is
  unknown, which geometric work does not need;
- the weight compensator's law, where the file states one (the ``<numeric>``
  ``testbed:compensator``, :func:`compensator_constants`);
- how the controller's joint angles map to the model's (the ``<numeric>``
  ``testbed:controller_coupling``, ``testbed:controller_offset_deg`` and
  ``testbed:controller_range_deg``, :func:`controller_angles`), where the file states it, and the
  smallest step the controller takes (the ``<numeric>`` ``testbed:controller_resolution_deg``,
  :func:`controller_resolution`; 0.001° where the file states none);
- each axis's speed limit (the ``<numeric>`` ``testbed:joint_speed_deg_s``,
  :func:`joint_speeds`) and who makes the arm and in which language its controller is
  programmed (the texts ``testbed:maker`` and ``testbed:robot_language``,
  :func:`controller_identity`), where the file states them;
- the tool: the body carrying the ``smr`` site, the last link or a body fixed to it, and its target
  sites (:func:`target_sites`): ``smr`` and every site named ``smr_<name>`` on the same body;
- keyframes (``test``, ``home``), a reach estimate, the model's own parameter names (the
  ``<custom>`` texts ``testbed:aliases`` and ``testbed:sets``) and its rated force (the text
  ``testbed:rated_force_N``).

That pinocchio reads the file as MuJoCo does is checked in :mod:`testbed.robot.pinocchio_model`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from testbed.errors import ModelFileError

SMR_SITE = "smr"
FLANGE_SITE = "attachment_site"
_ALIASES_TEXT = "testbed:aliases"  # "alias=generic" pairs, separated by white space
_SETS_TEXT = "testbed:sets"  # "name = member member ...", separated by ";"
_RATED_FORCE_TEXT = "testbed:rated_force_N"  # the rated payload's weight, one number in [N]
_STIFFNESS_NUMERIC = "testbed:stiffness_Nm_per_rad"  # one per joint, chain order, [N*m/rad] or [N/m]
_KP_IS_STIFFNESS_TEXT = "testbed:kp_is_stiffness"  # "true": the position servos are the springs
_COMPENSATOR_NUMERIC = "testbed:compensator"  # joint number, φ_ref [rad], τ_ref [N*m], c, share
_COUPLING_NUMERIC = "testbed:controller_coupling"  # C, n*n numbers row-major: q_model = C q_c + o
_OFFSET_NUMERIC = "testbed:controller_offset_deg"  # o, one per joint, [deg] ([mm] for a slide)
_CONTROLLER_RANGE_NUMERIC = "testbed:controller_range_deg"  # "lower upper" per joint, [deg] ([mm])
_RESOLUTION_NUMERIC = "testbed:controller_resolution_deg"  # one, or one per joint, [deg] ([mm])
DEFAULT_CONTROLLER_RESOLUTION = 0.001  # [deg] ([mm] for a slide): what controllers show and take
_SPEED_NUMERIC = "testbed:joint_speed_deg_s"  # one per controller axis, [deg/s] ([mm/s] for a slide)
_MAKER_TEXT = "testbed:maker"  # "KUKA", "FANUC", …
_LANGUAGE_TEXT = "testbed:robot_language"  # "KRL", "TP", "URScript", …
# A coupling this ill-conditioned loses the controller's angles to round-off: refused as singular.
_SINGULAR_COUPLING_CONDITION = 1e12
# Below this, a position actuator's kp [N*m/rad] is a servo gain of menagerie's kind: an arm's
# joints are 1e4 (a cobot's wrist) to 1e7 N*m/rad stiff (docs/robot.md, "Joint stiffness").
_SERVO_GAIN_BELOW_NM_PER_RAD = 1e4

_JOINT_TYPES = {mujoco.mjtJoint.mjJNT_FREE: "free", mujoco.mjtJoint.mjJNT_BALL: "ball",
                mujoco.mjtJoint.mjJNT_SLIDE: "slide", mujoco.mjtJoint.mjJNT_HINGE: "hinge"}


@dataclass(frozen=True)
class JointChain:
    """The serial chain of an MJCF model, in order from the base.

    Attributes:
        joints: MuJoCo joint ids, shape (n,).
        bodies: The body of each joint, shape (n,).
        prismatic: Shape (n,), whether each joint slides.
        tool_body: The body carrying the SMR site: the last link or a body fixed to it.
    """

    joints: np.ndarray
    bodies: np.ndarray
    prismatic: np.ndarray
    tool_body: int


def compile_mjcf(path: Path) -> mujoco.MjModel:
    """Compile an MJCF file, turning MuJoCo's errors into ones that name the file."""
    if not path.is_file():
        raise ModelFileError(
            f"model file {path} does not exist; pass the path of an MJCF file, or reinstall the "
            f"project in editable mode (pip install -e .) so that assets/ is found"
        )
    try:
        return mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        raise ModelFileError(f"MuJoCo cannot read {path}: {exc}") from exc


def joint_chain(model: mujoco.MjModel, path: Path) -> JointChain:
    """The chain of hinge and slide joints from the base to the ``smr`` site, or a refusal."""
    if model.njnt == 0:
        raise ModelFileError(f"{path}: the model has no joints; a serial arm has hinges or slides")
    for j in range(model.njnt):
        kind = _JOINT_TYPES[int(model.jnt_type[j])]
        if kind not in ("hinge", "slide"):
            raise ModelFileError(
                f"{path}: joint '{_name(model, mujoco.mjtObj.mjOBJ_JOINT, j)}' is a {kind} joint; "
                f"a serial arm has hinge and slide joints only"
            )
    for b in range(model.nbody):
        if model.body_jntnum[b] > 1:
            raise ModelFileError(
                f"{path}: body '{_name(model, mujoco.mjtObj.mjOBJ_BODY, b)}' has "
                f"{model.body_jntnum[b]} joints; give each joint its own body"
            )
    joint_bodies = [int(b) for b in model.jnt_bodyid]
    chain = _follow_chain(model, joint_bodies, path)
    tool = _tool_body(model, chain[-1], path)
    joints = np.array([model.body_jntadr[b] for b in chain])  # 0 … n-1: MuJoCo numbers by body
    for j, body in zip(joints, chain, strict=True):
        if not (_name(model, mujoco.mjtObj.mjOBJ_JOINT, j)
                and _name(model, mujoco.mjtObj.mjOBJ_BODY, body)):
            raise ModelFileError(
                f"{path}: joint #{j} or its body has no name; name every joint and the bodies "
                f"that carry them (the testbed edits them by name)"
            )
    if not _name(model, mujoco.mjtObj.mjOBJ_BODY, tool):
        raise ModelFileError(f"{path}: the body carrying the '{SMR_SITE}' site has no name; name it")
    prismatic = model.jnt_type[joints] == mujoco.mjtJoint.mjJNT_SLIDE
    return JointChain(joints, np.array(chain), prismatic, tool)


def _follow_chain(model: mujoco.MjModel, joint_bodies: list[int], path: Path) -> list[int]:
    """The joint bodies in order, each the only joint body below the previous (or the world)."""
    below: dict[int, list[int]] = {}
    for body in joint_bodies:
        below.setdefault(_joint_ancestor(model, body), []).append(body)
    for parent, children in below.items():
        if len(children) > 1:
            names = ", ".join(f"'{_name(model, mujoco.mjtObj.mjOBJ_BODY, c)}'" for c in children)
            where = "the world" if parent == 0 else \
                f"body '{_name(model, mujoco.mjtObj.mjOBJ_BODY, parent)}'"
            raise ModelFileError(
                f"{path}: not a serial chain: {where} carries two child bodies with joints "
                f"({names}); the testbed calibrates one serial arm (remove the branch, e.g. a "
                f"gripper's fingers)"
            )
    chain, parent = [], 0
    while parent in below:
        parent = below[parent][0]
        chain.append(parent)
    return chain


def _joint_ancestor(model: mujoco.MjModel, body: int) -> int:
    """The nearest ancestor of a body that has a joint (0, the world, if none)."""
    body = int(model.body_parentid[body])
    while body != 0 and model.body_jntnum[body] == 0:
        body = int(model.body_parentid[body])
    return body


def _tool_body(model: mujoco.MjModel, last_link: int, path: Path) -> int:
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, SMR_SITE)
    if site < 0:
        raise ModelFileError(
            f"{path}: no site named '{SMR_SITE}'; add the measured point (the SMR's centre) as "
            f"<site name=\"{SMR_SITE}\" pos=\"...\"/> to the tool body or the last link"
        )
    tool = int(model.site_bodyid[site])
    if tool != last_link and (model.body_jntnum[tool] or _joint_ancestor(model, tool) != last_link):
        raise ModelFileError(
            f"{path}: the '{SMR_SITE}' site is on body "
            f"'{_name(model, mujoco.mjtObj.mjOBJ_BODY, tool)}', which is not the last link "
            f"'{_name(model, mujoco.mjtObj.mjOBJ_BODY, last_link)}' nor a body fixed to it; move it "
            f"to the tool"
        )
    flange = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, FLANGE_SITE)
    if flange >= 0 and int(model.site_bodyid[flange]) not in (tool, last_link):
        raise ModelFileError(
            f"{path}: the '{FLANGE_SITE}' site must be on the tool body or the last link"
        )
    return tool


def target_sites(model: mujoco.MjModel, chain: JointChain, path: Path) -> tuple[str, ...]:
    """The tool's target sites (the SMRs a tracker can measure): ``smr`` first, then every site
    named ``smr_<name>``, in the file's order.

    Raises:
        ModelFileError: an ``smr_<name>`` site on another body than the ``smr`` site's.
    """
    names = [_name(model, mujoco.mjtObj.mjOBJ_SITE, s) for s in range(model.nsite)]
    extra = [name for name in names if name.startswith(SMR_SITE + "_")]
    for name in extra:
        body = int(model.site_bodyid[names.index(name)])
        if body != chain.tool_body:
            raise ModelFileError(
                f"{path}: the target site '{name}' is on body "
                f"'{_name(model, mujoco.mjtObj.mjOBJ_BODY, body)}', not on the tool body "
                f"'{_name(model, mujoco.mjtObj.mjOBJ_BODY, chain.tool_body)}' that carries the "
                f"'{SMR_SITE}' site; move it to the tool body (every target is on the one tool)"
            )
    return (SMR_SITE, *extra)


def joint_limits(model: mujoco.MjModel, chain: JointChain, path: Path):
    """Lower and upper limits of each joint, shapes (n,), in [rad] or [m]."""
    lower = model.jnt_range[chain.joints, 0].copy()
    upper = model.jnt_range[chain.joints, 1].copy()
    for i, j in enumerate(chain.joints):
        if model.jnt_limited[j]:
            continue
        if chain.prismatic[i]:
            raise ModelFileError(
                f"{path}: slide joint '{_name(model, mujoco.mjtObj.mjOBJ_JOINT, j)}' has no range; "
                f"give it range=\"lower upper\" in [m]"
            )
        lower[i], upper[i] = -np.pi, np.pi
    return lower, upper


def position_servos(model: mujoco.MjModel, path: Path | str = "the model") -> dict[int, int]:
    """The position actuator of each joint that has one, joint id -> actuator id.

    Raises:
        ModelFileError: a position actuator with a gear other than 1, or two on one joint.
    """
    servos: dict[int, int] = {}
    for a in range(model.nu):
        if model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT or not _is_position(model, a):
            continue
        joint = int(model.actuator_trnid[a, 0])
        name = _name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or f"#{a}"
        if model.actuator_gear[a, 0] != 1.0:
            raise ModelFileError(
                f"{path}: position actuator '{name}' has gear {model.actuator_gear[a, 0]:g}; the "
                f"virtual-joint spring needs gear 1 (fold the gear into kp: kp * gear^2)"
            )
        if joint in servos:
            raise ModelFileError(
                f"{path}: joint '{_name(model, mujoco.mjtObj.mjOBJ_JOINT, joint)}' has two position "
                f"actuators; keep one"
            )
        servos[joint] = a
    return servos


def joint_stiffness(model: mujoco.MjModel, chain: JointChain, path: Path):
    """The joint stiffness the file states, and its position actuators.

    Returns:
        ``(actuators, kp, stiffness)``: each joint's position actuator (-1: none) and its gain kp
        (inf: none), shapes (n,); and the stated stiffness, shape (n,), in [N*m/rad] ([N/m] for a
        slide), inf for a rigid joint, or None when the file states none.

    Raises:
        ModelFileError: a statement that is malformed, or two statements.
    """
    servos = position_servos(model, path)
    actuators = np.array([servos.get(int(j), -1) for j in chain.joints])
    kp = np.array([model.actuator_gainprm[a, 0] if a >= 0 else np.inf for a in actuators])
    stated = _numeric(model, _STIFFNESS_NUMERIC)
    flag = _texts(model).get(_KP_IS_STIFFNESS_TEXT)
    if flag is not None and flag.strip().lower() not in ("true", "false"):
        raise ModelFileError(f"{path}: {_KP_IS_STIFFNESS_TEXT} = '{flag}' is neither 'true' nor "
                             f"'false'; write data=\"true\" if the position actuators' kp are the "
                             f"joint stiffness, else state it as {_STIFFNESS_NUMERIC}")
    kp_is_stiffness = flag is not None and flag.strip().lower() == "true"
    if stated is not None and kp_is_stiffness:
        raise ModelFileError(f"{path}: the file states its joint stiffness twice ({_STIFFNESS_NUMERIC} "
                             f"and {_KP_IS_STIFFNESS_TEXT} = true); keep one")
    if kp_is_stiffness:
        return actuators, kp, kp.copy()
    if stated is None:
        return actuators, kp, None
    n = len(chain.joints)
    if len(stated) != n or not np.all(stated > 0):
        raise ModelFileError(
            f"{path}: {_STIFFNESS_NUMERIC} = {_values(stated)} must give {n} positive stiffnesses, "
            f"one per joint in chain order, in [N*m/rad] ([N/m] for a slide; inf for a rigid joint)")
    return actuators, kp, stated.copy()


def stiffness_fix(path: Path, joint_names, kp: np.ndarray) -> str:
    """What a file without a stiffness statement is told: its actuators' kp and the lines to add."""
    servos = np.isfinite(kp)
    gains = ", ".join(f"{name} {k:g}" for name, k, s in zip(joint_names, kp, servos, strict=True)
                      if s)
    told = (f"its position actuators' kp ({gains} N*m/rad) are controller gains unless the file "
            f"says otherwise" if servos.any() else "it has no position actuators")
    if servos.any() and np.all(kp[servos] < _SERVO_GAIN_BELOW_NM_PER_RAD):
        told += ("; these are a servo's gains of menagerie's kind, not a stiffness: an arm's "
                 "joints are 1e4 to 1e7 N*m/rad stiff, so read as "
                 "stiffness they would make the arm hundreds to thousands of times too soft")
    example = " ".join("k" + str(j + 1) for j in range(len(kp)))
    return (f"{path} states no joint stiffness: {told}. Add to its <custom> the joints' stiffness "
            f"in [N*m/rad], one per joint in chain order: <numeric name=\"{_STIFFNESS_NUMERIC}\" "
            f"data=\"{example}\"/>; or, if the position actuators are the joint springs (kp = 1 / "
            f"compliance, as in assets/), <text name=\"{_KP_IS_STIFFNESS_TEXT}\" data=\"true\"/>")


def compensator_constants(model: mujoco.MjModel, chain: JointChain, path: Path):
    """The weight compensator's law the file states: ``(joint, φ_ref [rad], τ_ref [N*m], c
    [N*m/rad], share)`` with ``joint`` 0-based, or None.

    The ``testbed:compensator`` numeric gives ``τ_c(φ) = τ_ref + c (φ - φ_ref)`` on the hinge
    numbered ``joint`` (1-based, chain order), and the share of the arm's gravity torque there it
    was sized to balance (:mod:`testbed.robot.compensator`).

    Raises:
        ModelFileError: not five finite numbers, a joint number that is no hinge of the chain, a
            rate c that does not fall (c >= 0) or a share outside (0, 1].
    """
    values = _numeric(model, _COMPENSATOR_NUMERIC)
    if values is None:
        return None
    layout = ("give data=\"joint phi_ref_rad tau_ref_Nm c_Nm_per_rad share\": the joint's number "
              "(1-based, chain order), the reference angle, the torque there, the rate (< 0) and "
              "the share of the gravity torque it balances, in (0, 1]")
    if len(values) != 5 or not np.all(np.isfinite(values)):
        raise ModelFileError(f"{path}: {_COMPENSATOR_NUMERIC} = {_values(values)}: {layout}")
    number, reference, torque, rate, share = (float(v) for v in values)
    n = len(chain.joints)
    if number != int(number) or not 1 <= number <= n or chain.prismatic[int(number) - 1]:
        raise ModelFileError(f"{path}: {_COMPENSATOR_NUMERIC} acts on joint number {number:g}, which "
                             f"is no hinge of the {n}-joint chain; {layout}")
    if not rate < 0 or not 0 < share <= 1:
        raise ModelFileError(f"{path}: {_COMPENSATOR_NUMERIC} has rate c = {rate:g} N*m/rad and share "
                             f"{share:g}; a spring's torque falls as it turns (c < 0): {layout}")
    return int(number) - 1, reference, torque, rate, share


def controller_angles(model: mujoco.MjModel, chain: JointChain, path: Path):
    """The map from the controller's joint angles to the model's the file states, in the tables'
    units: ``(C (n, n), o (n,), lower (n,), upper (n,))`` in [deg] ([mm] for a slide), or None.

    q_model = C q_controller + o; a file that states only some of the three numerics gets the
    identity C, zero offsets and no controller range (±inf) for the others.

    Raises:
        ModelFileError: a count other than n*n, n or 2n, a number that is not finite (a range end
            may be ±inf), a coupling that cannot be inverted, or a range whose lower end is not
            below its upper.
    """
    coupling, offset, bounds = (_numeric(model, name) for name in
                                (_COUPLING_NUMERIC, _OFFSET_NUMERIC, _CONTROLLER_RANGE_NUMERIC))
    if coupling is None and offset is None and bounds is None:
        return None
    n = len(chain.joints)
    identity = " ".join("1" if i == j else "0" for i in range(n) for j in range(n))
    if coupling is None:
        coupling = np.eye(n).ravel()
    if len(coupling) != n * n or not np.all(np.isfinite(coupling)):
        raise ModelFileError(
            f"{path}: {_COUPLING_NUMERIC} = {_values(coupling)} must give the {n}x{n} = {n * n} "
            f"finite numbers of C, row by row, with q_model = C q_controller + offset (the "
            f"identity is data=\"{identity}\")")
    coupling = coupling.reshape(n, n)
    if not np.linalg.cond(coupling) < _SINGULAR_COUPLING_CONDITION:
        raise ModelFileError(
            f"{path}: {_COUPLING_NUMERIC} = {_values(coupling.ravel())} is singular (det C = "
            f"{np.linalg.det(coupling):.3g}): the controller's angles cannot be recovered from the "
            f"model's; each model angle is a combination of the controller's, with one row per "
            f"model joint and independent rows (FANUC's J2/J3, theta3 = J3 + J2, is the identity "
            f"with a 1 in row 3, column 2)")
    if offset is None:
        offset = np.zeros(n)
    if len(offset) != n or not np.all(np.isfinite(offset)):
        raise ModelFileError(
            f"{path}: {_OFFSET_NUMERIC} = {_values(offset)} must give {n} finite offsets, one per "
            f"joint in chain order, in [deg] ([mm] for a slide): the model's angle when the "
            f"controller shows 0")
    if bounds is None:
        bounds = np.tile([-np.inf, np.inf], n)
    if len(bounds) != 2 * n or np.any(np.isnan(bounds)) or not np.all(bounds[0::2] < bounds[1::2]):
        raise ModelFileError(
            f"{path}: {_CONTROLLER_RANGE_NUMERIC} = {_values(bounds)} must give {2 * n} numbers, "
            f"'lower upper' for each joint in chain order, in the controller's [deg] ([mm] for a "
            f"slide), lower below upper (-inf inf: no controller limit on that joint)")
    return coupling, offset, bounds[0::2].copy(), bounds[1::2].copy()


def controller_resolution(model: mujoco.MjModel, chain: JointChain, path: Path) -> np.ndarray:
    """The controller's step in each of its joint angles, shape (n,), in [deg] ([mm] for a slide):
    the file's ``testbed:controller_resolution_deg`` (one number for every joint, or one per joint
    in chain order), else :data:`DEFAULT_CONTROLLER_RESOLUTION`.

    Raises:
        ModelFileError: not 1 or n positive finite numbers.
    """
    n = len(chain.joints)
    steps = _numeric(model, _RESOLUTION_NUMERIC)
    if steps is None:
        return np.full(n, DEFAULT_CONTROLLER_RESOLUTION)
    if len(steps) not in (1, n) or not np.all(np.isfinite(steps) & (steps > 0)):
        raise ModelFileError(
            f"{path}: {_RESOLUTION_NUMERIC} = {_values(steps)} must give one positive finite step for "
            f"every joint, or {n}, one per joint in chain order, in the controller's [deg] ([mm] for "
            f"a slide): the smallest change of a joint angle the controller takes, e.g. "
            f"data=\"{DEFAULT_CONTROLLER_RESOLUTION}\"")
    return np.broadcast_to(steps, (n,)).copy()


def joint_speeds(model: mujoco.MjModel, chain: JointChain, path: Path) -> np.ndarray | None:
    """Each controller axis's speed limit the file states, shape (n,), in [deg/s] ([mm/s] for a
    slide), or None.

    Raises:
        ModelFileError: not n positive finite numbers.
    """
    speeds = _numeric(model, _SPEED_NUMERIC)
    if speeds is None:
        return None
    n = len(chain.joints)
    if len(speeds) != n or not np.all(np.isfinite(speeds) & (speeds > 0)):
        raise ModelFileError(
            f"{path}: {_SPEED_NUMERIC} = {_values(speeds)} must give {n} positive finite speeds, "
            f"one per axis in chain order, in the controller's [deg/s] ([mm/s] for a slide): the "
            f"maker's maximum axis speeds")
    return speeds


def controller_identity(model: mujoco.MjModel) -> tuple[str, str]:
    """``(maker, language)`` of the texts ``testbed:maker`` and ``testbed:robot_language``,
    each "" where the file states none."""
    texts = _texts(model)
    return texts.get(_MAKER_TEXT, "").strip(), texts.get(_LANGUAGE_TEXT, "").strip()


def _numeric(model: mujoco.MjModel, name: str) -> np.ndarray | None:
    index = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, name)
    if index < 0:
        return None
    start, size = model.numeric_adr[index], model.numeric_size[index]
    return model.numeric_data[start : start + size].copy()


def _values(values: np.ndarray) -> str:
    return "'" + " ".join(f"{v:g}" for v in values) + "'"


def _is_position(model: mujoco.MjModel, a: int) -> bool:
    """A position servo: force kp (ctrl - q) (- kv qdot), the virtual-joint spring."""
    kp = model.actuator_gainprm[a, 0]
    return bool(model.actuator_gaintype[a] == mujoco.mjtGain.mjGAIN_FIXED
                and model.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_AFFINE
                and model.actuator_dyntype[a] == mujoco.mjtDyn.mjDYN_NONE
                and kp > 0 and model.actuator_biasprm[a, 1] == -kp
                and model.actuator_biasprm[a, 0] == 0.0)


def shift_rotations(model: mujoco.MjModel, chain: JointChain) -> np.ndarray:
    """The frame of each placement's translation parameters, shape (n+1, 3, 3).

    Entry i is the rotation of the parent body of joint i's body (i = n: of the tool body) in the
    frame of the joint before it (the world for i = 0): the identity, unless a body without a joint
    sits between the two and turns.
    """
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    frames = np.eye(3)[None].repeat(len(chain.joints) + 1, axis=0)
    carriers = [0, *chain.bodies]  # the body whose frame each placement's parent hangs from
    placed = [*chain.bodies] + ([chain.tool_body] if chain.tool_body != chain.bodies[-1] else [])
    for i, body in enumerate(placed):
        parent = int(model.body_parentid[body])
        if parent != carriers[i]:
            frames[i] = data.xmat[carriers[i]].reshape(3, 3).T @ data.xmat[parent].reshape(3, 3)
    return frames


def keyframes(model: mujoco.MjModel) -> dict[str, np.ndarray]:
    """Every named keyframe's joint values, in [rad] or [m]."""
    return {_name(model, mujoco.mjtObj.mjOBJ_KEY, k): model.key_qpos[k].copy()
            for k in range(model.nkey) if _name(model, mujoco.mjtObj.mjOBJ_KEY, k)}


def reach_mm(model: mujoco.MjModel, chain: JointChain, lower, upper) -> float:
    """The SMR's largest distance from the first joint's anchor, stretched out, in [mm].

    The sum of the distances between consecutive joint anchors and from the last one to the SMR at
    the model's reference pose, plus each slide's longest travel: an upper bound, and the scale
    of the robot for work-cell defaults.
    """
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    points = [*data.xanchor[chain.joints], data.site(SMR_SITE).xpos]
    length = sum(np.linalg.norm(b - a) for a, b in zip(points[:-1], points[1:], strict=True))
    travel = np.maximum(np.abs(lower), np.abs(upper))[chain.prismatic].sum()
    return float(1000.0 * (length + travel))


def parameter_names(model: mujoco.MjModel, path: Path):
    """The model's own parameter names: ``(aliases {alias: generic}, sets {name: members})``."""
    texts = _texts(model)
    aliases: dict[str, str] = {}
    for pair in texts.get(_ALIASES_TEXT, "").split():
        alias, sep, generic = pair.partition("=")
        if not (sep and alias and generic):
            raise ModelFileError(f"{path}: '{pair}' in {_ALIASES_TEXT} is not alias=generic_name")
        aliases[alias] = generic
    sets: dict[str, tuple[str, ...]] = {}
    for entry in filter(str.strip, texts.get(_SETS_TEXT, "").split(";")):
        name, sep, members = entry.partition("=")
        if not (sep and name.strip() and members.split()):
            raise ModelFileError(f"{path}: '{entry.strip()}' in {_SETS_TEXT} is not name = members")
        sets[name.strip()] = tuple(members.split())
    return aliases, sets


def rated_force_N(model: mujoco.MjModel, path: Path) -> float | None:
    """The rated payload's weight of the ``testbed:rated_force_N`` text, in [N]; None without one."""
    texts = _texts(model)
    if _RATED_FORCE_TEXT not in texts:
        return None
    try:
        force = float(texts[_RATED_FORCE_TEXT])
    except ValueError:
        force = float("nan")
    if not (np.isfinite(force) and force > 0):
        raise ModelFileError(f"{path}: {_RATED_FORCE_TEXT} = '{texts[_RATED_FORCE_TEXT]}' is not a "
                             f"positive number of newtons; give the rated payload's weight in [N]")
    return force


def _name(model: mujoco.MjModel, kind, index: int) -> str:
    return mujoco.mj_id2name(model, kind, int(index)) or ""


def _texts(model: mujoco.MjModel) -> dict[str, str]:
    return {_name(model, mujoco.mjtObj.mjOBJ_TEXT, t): _text(model, t) for t in range(model.ntext)}


def _text(model: mujoco.MjModel, index: int) -> str:
    start, size = model.text_adr[index], model.text_size[index]
    return bytes(model.text_data[start : start + size]).rstrip(b"\0").decode()
