"""The identified robot as a model file: MJCF (with a scene holding the tracker) or URDF.

:func:`calibrated_robot` applies an identified model's values to the robot's MuJoCo specification;
:func:`write_mjcf` and :func:`write_urdf` write it. ``python -m testbed export-model`` is the
command.
"""

from testbed.calibrated_model.calibrated_robot import CalibratedRobot, calibrated_robot
from testbed.calibrated_model.mjcf_file import write_mjcf
from testbed.calibrated_model.urdf_file import write_urdf

__all__ = ["CalibratedRobot", "calibrated_robot", "write_mjcf", "write_urdf"]
