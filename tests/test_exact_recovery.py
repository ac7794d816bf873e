"""Exact recovery on every shipped robot: noise off, a truth the model can describe, 1e-6 mm.

Each arm of assets/ is copied with three targets on its tool (``smr``, ``smr_b``, ``smr_c``) and a
controller coupling (the FANUC's own J2/J3; on the others q3_model = q3_controller +
q2_controller, stated in the copy), so plan and measurement files carry controller angles. The
truth, drawn by ``measure`` from the configuration's ``[truth]``: every parameter the minimal set
keeps off nominal (joint placements and offsets, each target's placement), the compliances at
1.25 times the file's (the model starts rigid and identifies those the weight shows), the tracker
misregistered (10 mm, 0.5° spreads), the links weighing with the 5 kg tool and, on the KR 270 and
the FANUC, the balancer of the second axis. The model states the same weight.
``measure --sigma-mm 0`` → ``identify`` → ``predict`` on 60 new poses, each measuring the three
targets, against what the same truth's tracker reads there.
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from robot_files import ASSET_ARMS
from threadpoolctl import threadpool_limits

from testbed.campaign.config import load_config
from testbed.cli import identify, measure, predict
from testbed.estimator.identified_model_file import read_identified_model
from testbed.estimator.minimal_set import candidates
from testbed.pose_set import POSITION_COLUMNS, PoseSet
from testbed.robot.robot_model import load_robot

TOLERANCE_MM = 1e-6
FIT_POSES, NEW_POSES = 15, 60  # 45 fitted rows for the 38 (43 on the iiwa 14) parameters
COMPLIANCE_SCALE = 1.25  # the truth's compliances against the model file's
_SMR_SITE = re.compile(r'<site name="smr" pos="([^"]*)"[^>]*/>')


@pytest.fixture(autouse=True)
def _one_blas_thread():
    """The minimal sets factorise 1,800 rows per arm: on two cores shared by two test workers, a
    BLAS thread pool per worker makes each QR 15-35 times slower than one thread does (130-270
    ms against 8 ms for 1,800 x 50 on this testbed's machine)."""
    with threadpool_limits(limits=1):
        yield


def _copy(arm: str, folder: Path) -> Path:
    """The arm's model file with two more targets beside its SMR and, where the file states no
    coupling, q3_model = q3_controller + q2_controller."""
    source = ASSET_ARMS[arm]
    text = source.read_text(encoding="utf-8")
    smr = _SMR_SITE.search(text)
    x, _, z = (float(v) for v in smr.group(1).split())
    more = (f'<site name="smr_b" pos="{-0.8 * x:g} {0.6 * x:g} {0.9 * z:g}" size="0.0191"/>'
            f'<site name="smr_c" pos="{0.2 * x:g} {-x:g} {0.7 * z:g}" size="0.0191"/>')
    text = text.replace(smr.group(0), smr.group(0) + more)
    if "testbed:controller_coupling" not in text:
        coupling = np.eye(load_robot(source).n_joints)
        coupling[2, 1] = 1.0
        data = " ".join(f"{v:g}" for v in coupling.ravel())
        text = text.replace("<custom>", f'<custom>\n    <numeric name="testbed:controller_coupling" '
                                        f'data="{data}"/>', 1)
    path = folder / source.name
    path.write_text(text, encoding="utf-8")
    return path


def _config(path: Path, robot_file: Path, truth: str = "") -> Path:
    """An unloaded scenario in the tracker's frame whose model weighs as its truth does: the
    cell's candidates (every placement and offset, the targets, the base frame, the compliances)
    reduced to the minimal set."""
    path.write_text(f"""[robot]
model = "{robot_file}"
[scenario]
name = "combined"
parameters = "{candidates(geometric=True, compliances=True, frames=True)}"
minimal_set = true
max_force_N = 0
test_force_N = [0.0, 0.0, 0.0]
[tracker]
frame = "tracker"
[model]
gravity = true
[truth]
gravity = true
{truth}""", encoding="utf-8")
    return path


def _truth(kept, robot) -> tuple[str, np.ndarray]:
    """The ``[truth]`` keys of a truth the kept parameters describe, and its compliances."""
    geometric = [s.name for s in kept.specs if s.kind not in ("compliance", "frame")]
    compliances = COMPLIANCE_SCALE * np.asarray(robot.compliance_rad_per_Nm, dtype=float)
    keys = (f'deviating = "{"+".join(geometric)}"\nregistration_std_mm = 10.0\n'
            f'registration_std_deg = 0.5\ncompliances_rad_per_Nm = '
            f'[{", ".join(repr(float(k)) for k in compliances)}]\n')
    return keys, compliances


def _run(command, *args) -> None:
    assert command.main([str(a) for a in args]) == 0


@pytest.mark.parametrize("arm", sorted(ASSET_ARMS))
def test_noise_free_measurements_of_a_truth_the_model_describes_predict_new_poses_to_1e_6_mm(
        arm, tmp_path, capsys):
    robot_file = _copy(arm, tmp_path)
    robot = load_robot(robot_file)
    assert robot.targets == ("smr", "smr_b", "smr_c")
    assert not np.array_equal(robot.controller.coupling, np.eye(robot.n_joints))
    probe = _config(tmp_path / "probe.toml", robot_file, 'deviating = ""\n')  # nothing drawn
    kept = load_config(probe).resolved().parameters  # what identify will identify
    keys, compliances = _truth(kept, robot)
    config = _config(tmp_path / "config.toml", robot_file, keys)

    rng = np.random.default_rng(20)
    q = robot.random_configurations(rng, FIT_POSES + NEW_POSES)
    plan = PoseSet.unloaded(q).each_target(range(3))
    plan.to_frame(robot).to_csv(tmp_path / "plan.csv", index=False)
    written = pd.read_csv(tmp_path / "plan.csv")  # the controller's angles, not the model's
    assert np.max(np.abs(written["q3_deg"] - np.rad2deg(plan.q_rad[:, 2]))) > 1.0
    _run(measure, "--plan", tmp_path / "plan.csv", "--config", config, "--seed", 7,
         "--sigma-mm", 0, "--out", tmp_path / "measured.csv")
    measured = pd.read_csv(tmp_path / "measured.csv")
    fitted = 3 * FIT_POSES
    measured.iloc[:fitted].to_csv(tmp_path / "fit.csv", index=False)
    new = measured.iloc[fitted:].drop(columns=[*POSITION_COLUMNS, "frame"])
    new.to_csv(tmp_path / "new.csv", index=False)
    _run(identify, "--measurements", tmp_path / "fit.csv", "--config", config, "--out",
         tmp_path / "identified.csv")
    _run(predict, "--identified", tmp_path / "identified.csv", "--poses", tmp_path / "new.csv",
         "--out", tmp_path / "predicted.csv")
    capsys.readouterr()

    truth_mm = measured.iloc[fitted:][list(POSITION_COLUMNS)].to_numpy()
    predicted_mm = pd.read_csv(tmp_path / "predicted.csv")[list(POSITION_COLUMNS)].to_numpy()
    error_mm = np.max(np.abs(predicted_mm - truth_mm))
    print(f"{arm}: {len(kept)} parameters, max error on {len(truth_mm)} new rows {error_mm:.2g} mm")
    assert error_mm <= TOLERANCE_MM
    model = read_identified_model(tmp_path / "identified.csv")
    nominal = replace(model, estimate=np.zeros(len(model.estimate)))  # before calibration
    nominal_mm = nominal.predict_mm(PoseSet.read_csv(tmp_path / "new.csv", robot), "tracker")
    assert np.median(np.linalg.norm(nominal_mm - truth_mm, axis=1)) > 1.0
    seen = model.parameters.compliances
    true_k = compliances[[s.index for s in seen.specs]]
    estimated_k = model.estimate[model.parameters.mask("compliance")]
    np.testing.assert_allclose(estimated_k, true_k, rtol=1e-6)  # the weight shows them exactly
