"""The masses a model file holds for an identified model's ``k_mass``: the file's masses scaled.

A ``k_mass`` (:mod:`testbed.robot.parameter_names`) is what joint j's sag under the weight shows
beyond its compliance with the nominal masses: masses s times the nominal ones give
k_mass,j = k_j (s - 1). A model file holds masses and joint stiffness, not per-joint products, so
it can hold the identified model when the joints say one scale: each joint with a spring says
s_j = 1 + k_mass,j / k_j (standard error σ_j = std(k_mass,j) / k_j, first order), the file takes
their inverse-variance mean s, and every link's mass and inertia and the calibration tool's mass
are s times the file's. Joints that disagree beyond ``AGREE_WITHIN_STD`` of their errors are
refused: the file would then sag otherwise than the identified model.
"""

from __future__ import annotations

import mujoco
import numpy as np

from testbed.errors import InputError

AGREE_WITHIN_STD = 3.0  # a joint's s_j this many standard errors from the common scale is refused
_EXACT = 1e-9  # how far s_j may lie from s where the standard errors are 0 (a model stated exactly)


def identified_mass_scale(model) -> float:
    """The common scale s of the masses an identified model's ``k_mass`` say (1 without any).

    Args:
        model: An :class:`~testbed.estimator.identified_model.IdentifiedModel`.

    Raises:
        InputError: a ``k_mass`` whose joint has no positive compliance identified, or joints
            whose scales disagree beyond their errors.
    """
    params = model.parameters
    compliance = {spec.index: (value, std) for spec, value, std in zip(
        params.specs, model.estimate, model.std, strict=True) if spec.kind == "compliance"}
    joints, scales, errors = [], [], []
    for spec, value, std in zip(params.specs, model.estimate, model.std, strict=True):
        if spec.kind != "mass":
            continue
        k = compliance.get(spec.index, (0.0, 0.0))[0]
        if not k > 0:
            raise InputError(
                f"the identified model holds {spec.name} = {value:.4g} rad/(N*m), the sag of a "
                f"joint whose compliance is not identified above 0: a model file scales the "
                f"masses of joints that yield; identify {spec.name} with its joint's compliance")
        joints.append(spec.name)
        scales.append(1.0 + value / k)
        errors.append(std / k)
    if not joints:
        return 1.0
    scales, errors = np.array(scales), np.array(errors)
    if np.all(errors > 0):
        weights = errors ** -2.0
        scale = float(np.sum(weights * scales) / np.sum(weights))
        apart = np.abs(scales - scale) > AGREE_WITHIN_STD * errors
    else:
        scale = float(np.mean(scales))
        apart = np.abs(scales - scale) > _EXACT * abs(scale)
    if apart.any():
        said = ", ".join(f"{name}: {s:.4g} ± {e:.2g}" for name, s, e in zip(
            joints, scales, errors, strict=True))
        raise InputError(
            f"the identified model's joints say different mass scales 1 + k_mass/k ({said}; "
            f"common {scale:.4g}): a model file holds one set of masses and would sag otherwise "
            f"than the model; predict and compensate with the identified model itself, or "
            f"export a model identified without 'mass' in its parameters")
    if not scale > 0:
        raise InputError(f"the identified model's k_mass say the masses are {scale:.4g} times the "
                         f"file's, not above 0; identify again with more loaded poses")
    return scale


def scale_body_masses(spec: mujoco.MjSpec, scale: float, keep: str) -> tuple[str, ...]:
    """Every body's mass and rotational inertia times ``scale``, its centre of mass kept, but the
    body ``keep`` (the tool's, whose point mass the weight sets); returns the bodies scaled."""
    compiled = spec.compile()
    scaled = []
    for i in range(1, compiled.nbody):
        name = compiled.body(i).name
        if name == keep or compiled.body_mass[i] == 0.0:
            continue
        if not name:
            raise InputError(f"body #{i} of the robot's file has no name, so the exported file "
                             f"cannot state its scaled mass; name every body that weighs")
        body = spec.body(name)
        body.explicitinertial = True
        body.mass = scale * compiled.body_mass[i]
        body.ipos = compiled.body_ipos[i].copy()
        body.iquat = compiled.body_iquat[i].copy()
        body.inertia = scale * compiled.body_inertia[i]
        body.fullinertia = [np.nan, 0.0, 0.0, 0.0, 0.0, 0.0]
        scaled.append(body.name)
    return tuple(scaled)
