"""What the marks on a snapshot mean, named from the colours and sizes the renderers draw them with.

The words come from the renderers' own constants (:mod:`testbed.rendering.snapshots`,
:mod:`testbed.rendering.cell_snapshots`, :mod:`testbed.rendering.scene`), so a legend cannot
describe a colour the pictures no longer have.
"""

from __future__ import annotations

import colorsys

from testbed.rendering import cell_snapshots, snapshots
from testbed.rendering.scene import Sizes
from testbed.robot.robot_model import RobotModel

# hue bands [deg] -> name; the hue circle starts and ends in red
_HUES = ((15, "red"), (45, "orange"), (75, "yellow"), (165, "green"), (255, "blue"),
         (315, "purple"), (360, "red"))


def colour_name(rgba) -> str:
    """A plain name for an RGBA colour (components in [0, 1]): ``translucent green``, ``red``."""
    r, g, b = (float(c) for c in rgba[:3])
    hue, _, saturation = colorsys.rgb_to_hls(r, g, b)
    if saturation < 0.2:
        name = "grey"
    else:
        name = next(label for limit, label in _HUES if 360 * hue < limit)
    return f"translucent {name}" if len(rgba) > 3 and rgba[3] < 1 else name


def marker_legend(robot: RobotModel, in_cell: bool, test_marker: bool = True) -> list[tuple[str, str]]:
    """The marks of a pose's snapshot, each with what it shows, in the order a reader meets them.

    Args:
        robot: The robot drawn (its reach sizes the marks, its rating the arrow).
        in_cell: Whether the snapshots are drawn in a work cell (the beam, the verdicts, the
            tracker's view).
        test_marker: Whether the test pose's SMR is marked.

    Returns:
        ``(mark, meaning)`` rows.
    """
    sizes = Sizes.of(robot)
    per_kN_mm = sizes.arrow_m_per_N * 1e6  # [m/N] -> [mm per 1000 N]
    rows = [("band at the top", "the pose's number, its joint values q [deg] ([mm] for a slide) as "
             "the controller shows them (the plan's columns), and the load on the SMR: force F "
             "[N], moment M [N*m], or 'no load'")]
    if test_marker:
        rows.append((f"{colour_name(snapshots.MARKER_RGBA)} sphere",
                     "where the SMR is at the test pose, the point whose accuracy ρ0 predicts "
                     f"({2 * sizes.marker_radius_m * 1000:.0f} mm across)"))
    rows += [
        (f"{colour_name(snapshots.SMR_HALO_RGBA)} ball at the tool",
         "the SMR, the tracker's target, at the pose drawn (a halo: the SMR itself is a few pixels)"),
        (f"{colour_name(snapshots.ARROW_RGBA)} arrow from the SMR",
         f"the force on the SMR of a loaded pose, along it, {per_kN_mm:.0f} mm long per 1000 N"),
    ]
    if in_cell:
        rows += [
            (f"{colour_name(cell_snapshots.SEEN_RGBA)} or {colour_name(cell_snapshots.BLOCKED_RGBA)} "
             "line from the tracker to the SMR",
             "the laser beam: green where C6 (line of sight) and C7 (the SMR's acceptance, the "
             "tracker's elevation range) hold, red where either fails"),
            (f"{colour_name(cell_snapshots.TINT_RGBA)} parts",
             "what a failing constraint names: C5's nearest pair, C6's blocker (the robot's as its "
             "collision geoms)"),
            ("band at the bottom", "each constraint's margin: green where it holds, red where not"),
            ("image right of each pose", "the tracker's view of it, with a cross-hair in the beam's "
             "colour round the SMR: what blocks the beam covers the cross-hair's centre"),
        ]
    return rows
