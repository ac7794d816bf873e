"""Reference evaluations by the two engines themselves, one configuration per call (slow, exact)."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin

from testbed.robot.parameters import Deviation, parameter_set
from testbed.robot.robot_model import FLANGE_SITE, SMR_SITE


def random_deviation(rng, selection="geometric12", scale=1.0, space=None) -> Deviation:
    """Lengths N(0, 0.5 mm), angles N(0, 0.05 deg): a robot as the scenarios draw one."""
    params = parameter_set(selection, space)
    lengths = rng.normal(0.0, 0.5, len(params))
    offsets = rng.normal(0.0, np.deg2rad(0.05), len(params))
    return Deviation(params, scale * np.where(np.array(params.units) == "mm", lengths, offsets))


def every_geometric_parameter(robot):
    """The full list ``geometric`` and the tool body's shifts: every parameter of the robot's
    geometry (not a compliance, nor the base frame's placement in a tracker's frame)."""
    return robot.parameter_set([s.name for s in robot.parameters.specs
                                if s.kind not in ("compliance", "mass", "frame")])


def mujoco_points(model, q_rad):
    data = mujoco.MjData(model)
    out = np.empty((len(q_rad), 2, 3))
    for i, q in enumerate(q_rad):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        out[i, 0] = data.site(FLANGE_SITE).xpos
        out[i, 1] = data.site(SMR_SITE).xpos
    return 1000.0 * out


def pinocchio_points(model, q_rad):
    data = model.createData()
    ids = [model.getFrameId(FLANGE_SITE), model.getFrameId(SMR_SITE)]
    out = np.empty((len(q_rad), 2, 3))
    for i, q in enumerate(q_rad):
        pin.framesForwardKinematics(model, data, q)
        out[i] = [data.oMf[f].translation for f in ids]
    return 1000.0 * out


def assert_jacobian_matches_central_differences(model, values, q_rad, wrench, compliance_step):
    """An estimator model's dp/dX against central differences of its own predictions, column by
    column to 1e-6 of the column's size (steps 1e-4 mm, 1e-7 rad, ``compliance_step``)."""
    _, jac = model.predict_with_jacobian(values, q_rad, wrench)
    steps_of = {"mm": 1e-4, "rad": 1e-7}
    steps = np.array([steps_of.get(spec.unit, compliance_step) for spec in model.parameters.specs])
    # every column's two steps in one batch (2p value sets at every pose), the model vectorised
    e = np.diag(steps)
    q = np.asarray(q_rad, dtype=float)
    stepped = model.predict_mm(np.concatenate([values + e, values - e]).reshape(
        (2 * len(steps),) + (1,) * (q.ndim - 1) + (len(steps),)), q, wrench)
    for col, spec in enumerate(model.parameters.specs):
        fd = (stepped[col] - stepped[len(steps) + col]) / (2 * steps[col])
        scale = np.abs(fd).max() + 1e-12
        np.testing.assert_allclose(jac[..., col], fd, rtol=0, atol=1e-6 * scale, err_msg=spec.name)
