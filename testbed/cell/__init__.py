"""The work cell in MuJoCo: collisions (C5), the beam's line of sight (C6) and the SMR's acceptance (C7).

:class:`CellModel` compiles a robot in a scenario's cell (:mod:`testbed.cell.scene` builds the
scene), :class:`CellChecker` checks batches of poses against it, and :class:`CellCheck` holds the
verdicts, the margins and the messages. :class:`CellMargins` finds how far each margin may move in
the cell as it will be on the day (the spreads of :class:`CellSpreads`), and :class:`MarginCheck`
the probability that the real cell keeps it. The package reads the robot and the scenario only:
the estimator's planners use it, and the truth side places its own robot in it to check a plan
against a drawn cell.
"""

from testbed.cell.cell_check import CellCheck
from testbed.cell.cell_checker import CellChecker
from testbed.cell.cell_model import REPORT_RANGE_MM, CellModel
from testbed.cell.margin_check import MarginCheck
from testbed.cell.margins import CellMargins, CellSpreads

__all__ = ["REPORT_RANGE_MM", "CellCheck", "CellChecker", "CellMargins", "CellModel", "CellSpreads",
           "MarginCheck"]
