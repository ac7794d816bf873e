"""``python -m testbed export-model``: the identified robot as a model file MuJoCo, pinocchio and ROS load.

    python -m testbed export-model --identified identified.csv --format mjcf --out kr270_calibrated.xml
    python -m testbed export-model --identified identified.csv --format urdf --out kr270_calibrated.urdf

Writes the robot's model file with the identified deviations applied (the links' and the targets'
placements, the joints' zero offsets baked into the links, the identified joint stiffness, the
arm's weight where the model has it: :mod:`testbed.calibrated_model`):

- ``mjcf``: the robot's own MJCF, edited, and ``<stem>_scene.xml`` beside it, the robot's scene
  including the calibrated file, with a body ``tracker`` at the tracker frame's identified
  placement;
- ``urdf``: a URDF of the same robot, the joint stiffness in comments (URDF has no element for
  it), a link per site, and a link ``tracker`` for a model identified in the tracker's frame.

The file's joint values are the model's angles; the controller's (plan, measurement and
identified.csv tables) map to them by the robot file's ``testbed:controller_coupling`` (the
file's header says so). Everything is checked before anything is written, and the files are
written atomically. Exit status 0, or 2 for a refusal (see :mod:`testbed.cli.common`): an
identified.csv of another model file (its SHA-256 differs), a model that does not state its
weight, a format the robot's geometry cannot take (a mesh in a URDF).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from testbed.cli.common import reports_errors
from testbed.cli.outputs import check_outputs
from testbed.errors import InputError

FORMATS = {"mjcf": ".xml", "urdf": ".urdf"}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m testbed export-model",
                                     description="Write the identified robot as an MJCF (with a "
                                     "scene holding the tracker) or a URDF model file.")
    parser.add_argument("--identified", required=True, type=Path,
                        help="the identified model, as python -m testbed identify writes it")
    parser.add_argument("--format", required=True, choices=tuple(FORMATS),
                        help="mjcf: MuJoCo's format (and a scene beside it); urdf: ROS's")
    parser.add_argument("--out", required=True, type=Path,
                        help="the model file to write (.xml for mjcf, .urdf for urdf)")
    return parser


@reports_errors
def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)

    from testbed.calibrated_model.calibrated_robot import calibrated_robot
    from testbed.calibrated_model.mjcf_file import scene_path, write_mjcf
    from testbed.calibrated_model.urdf_file import urdf_text
    from testbed.estimator.identified_model_file import read_identified_model

    suffix = FORMATS[args.format]
    if args.out.suffix.lower() != suffix:
        raise InputError(f"--out {args.out}: a {args.format} file ends in {suffix}; name it "
                         f"{args.out.with_suffix(suffix).name}")
    outputs = {"--out": args.out}
    if args.format == "mjcf":
        outputs["the scene beside --out"] = scene_path(args.out)
    check_outputs(outputs, {"--identified": args.identified})
    model = read_identified_model(args.identified)
    robot = calibrated_robot(model)
    if args.format == "mjcf":
        scene = write_mjcf(robot, args.out)
        written = [args.out, scene]
    else:
        text = urdf_text(robot)  # refuses before anything is written

        from testbed.atomic import write_text

        write_text(args.out, text)
        written = [args.out]
    print(f"calibrated {model.robot.mjcf_path.name} (scenario '{model.scenario}', "
          f"{len(model.parameters)} parameters, "
          f"{'with' if model.weight is not None else 'without'} the arm's weight); joint values "
          f"are the model's angles, not the controller's")
    for sentence in robot.held_rigid:
        print(f"note: {sentence}")
    for path in written:
        print(f"wrote {path}")
    return 0
