"""What a campaign sends back to the robot: its plan as a measuring program (``program/``) and
the calibrated model as files MuJoCo, pinocchio and ROS load (``calibrated/``).

The program is the one ``python -m testbed export-program`` writes (:mod:`testbed.program`): the
plan's poses as the shortest tour from ``home`` back to ``home``, every move checked along its
path, via points where a straight move is not free; a neutral CSV in the controller's angles, and
a KUKA KRL module where the model file states a KRL controller. A scenario with a work cell checks
the moves in it; one without checks them against the floor and the robot itself, the collisions
any cell has.

The calibrated model is the one ``python -m testbed export-model`` writes
(:mod:`testbed.calibrated_model`) from ``identified.csv``: an MJCF with its scene (the tracker at
its identified placement) and a URDF, the identified deviations applied, joint values in the
model's angles.

A plan the program cannot be made of (a pose the cell forbids, a move no via point frees), or a
robot whose geometry a URDF cannot hold (meshes), does not fail the campaign, whose numbers do
not depend on either: the stage records why, and the report says it.
"""

from __future__ import annotations

from pathlib import Path

from testbed.errors import InputError, ModelFileError

PROGRAM_NAME = "CALIB_TOUR"


def write_program(plan, scenario, folder: Path) -> dict:
    """Write the measuring program of ``plan`` into ``folder``; returns what the record keeps.

    Returns:
        ``{"program": {...}}``: the tour's order (plan rows from 1), its method, its times in [s]
        and the files written; or ``{"program": {"refused": why}}`` with nothing written.
    """
    from testbed.program import ProgramSettings, plan_tour
    from testbed.program.krl import write_krl
    from testbed.program.measuring_tour import tour_cell
    from testbed.program.neutral_csv import write_program_csv

    robot = scenario.robot
    settings = ProgramSettings()
    try:
        tour = plan_tour(plan, tour_cell(scenario), settings, beam=scenario.cell is not None)
    except (InputError, ModelFileError) as exc:
        return {"program": {"refused": str(exc)}}
    folder.mkdir(exist_ok=True)
    written = [write_program_csv(tour, robot, folder / f"{PROGRAM_NAME.lower()}.csv")]
    if robot.maker.upper() == "KUKA" and robot.robot_language.upper() == "KRL":
        written += write_krl(tour, robot, folder, PROGRAM_NAME, "plan.csv")
    return {"program": {
        "order": [int(row) for row in tour.plan_rows],
        "method": tour.tour.method,
        "straight_ptp_s": float(tour.tour.cost),
        "lower_bound_s": float(tour.tour.lower_bound),
        "via_points": int(tour.via_count),
        "move_s": float(tour.move_time_s),
        "measuring_s": float(tour.total_time_s),
        "load_changes": int(tour.load_changes),
        "checked_in": "the work cell" if scenario.cell is not None else "the floor and the robot itself",
        "velocity_percent": settings.velocity_percent,
        "settle_s": settings.settle_s,
        "measure_s": settings.measure_s,
        "files": [path.name for path in written],
    }}


def write_calibrated(model, folder: Path) -> dict:
    """Write the identified model ``model`` (an IdentifiedModel) into ``folder``: ``<robot>_calibrated.xml``
    with its scene, and ``<robot>_calibrated.urdf``; returns what the record keeps.

    Returns:
        ``{"calibrated": {"files": [...], "refused": {format: why}, "notes": [...]}}``, the
        notes saying which identified compliances the files hold rigid.
    """
    from testbed.calibrated_model import calibrated_robot, write_mjcf, write_urdf
    robot = calibrated_robot(model)
    stem = f"{model.robot.mjcf_path.stem}_calibrated"
    folder.mkdir(exist_ok=True)
    written, refused = [], {}
    try:
        xml = folder / f"{stem}.xml"
        written += [xml, write_mjcf(robot, xml)]
    except (InputError, ModelFileError) as exc:
        refused["mjcf"] = str(exc)
    try:
        write_urdf(robot, folder / f"{stem}.urdf")
        written.append(folder / f"{stem}.urdf")
    except (InputError, ModelFileError) as exc:
        refused["urdf"] = str(exc)
    return {"calibrated": {"files": [path.name for path in written], "refused": refused,
                           "notes": list(robot.held_rigid)}}

