"""The layout is the architecture: the truth/estimator wall and the one-way data flow, checked.

Every module's imports are read from its syntax tree (nothing is executed, so an import inside a
function counts as much as one at the top). A package may import only what its contract allows;
one test reads every module and names each module, line and forbidden import it finds.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "testbed"

# The pipeline's packages, upstream first. Each may not import the ones listed against it.
DOWNSTREAM = ("testbed.validation", "testbed.campaign", "testbed.cli", "testbed.bench")
FORBIDDEN: dict[str, tuple[str, ...]] = {
    # the shared description both engines read: knows neither side
    "testbed.robot": ("testbed.truth", "testbed.estimator", "testbed.resolution", "testbed.criteria",
                      "testbed.planning", "testbed.cell") + DOWNSTREAM,
    "testbed.scenario": ("testbed.truth", "testbed.estimator", "testbed.resolution",
                         "testbed.criteria", "testbed.planning", "testbed.cell") + DOWNSTREAM,
    # the work cell in MuJoCo: reads the robot and the scenario only, so that the planners may use
    # it without the truth (and the truth without the estimator)
    "testbed.cell": ("testbed.truth", "testbed.estimator", "testbed.resolution", "testbed.criteria",
                     "testbed.planning", "testbed.rendering", "testbed.executors") + DOWNSTREAM,
    # the wall: the estimator side never sees the truth
    "testbed.estimator": ("testbed.truth", "testbed.resolution", "testbed.criteria",
                          "testbed.planning") + DOWNSTREAM,
    # a scenario resolved on a robot: its intent made identifiable needs the estimator's minimal
    # set, so the resolution sits above the estimator and below every stage that takes it
    "testbed.resolution": ("testbed.truth", "testbed.criteria", "testbed.planning",
                           "testbed.cell") + DOWNSTREAM,
    "testbed.criteria": ("testbed.truth", "testbed.resolution", "testbed.planning") + DOWNSTREAM,
    "testbed.planning": ("testbed.truth",) + DOWNSTREAM,
    # the truth side reads the model file through testbed.robot and takes the resolved pieces it
    # needs (robot, TruthSpec, tracker), never the estimator or the resolution that imports it
    "testbed.truth": ("testbed.estimator", "testbed.resolution", "testbed.criteria",
                      "testbed.planning") + DOWNSTREAM,
    "testbed.validation": ("testbed.campaign", "testbed.cli", "testbed.bench"),
    # the identified robot as a model file: reads the estimator's identified model, never the truth
    "testbed.calibrated_model": ("testbed.truth", "testbed.resolution", "testbed.criteria",
                                 "testbed.planning", "testbed.cell", "testbed.rendering",
                                 "testbed.executors") + DOWNSTREAM,
    # the plan back on the robot: reads the plan, the robot and the cell, never either side's engine
    "testbed.program": ("testbed.truth", "testbed.estimator", "testbed.resolution",
                        "testbed.criteria", "testbed.planning", "testbed.rendering",
                        "testbed.executors") + DOWNSTREAM,
}


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(path: Path, source: str | None = None) -> list[tuple[int, str]]:
    """(line, dotted name) of every import in a file; ``from a import b`` counts as a and a.b."""
    tree = ast.parse(path.read_text() if source is None else source, filename=str(path))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against the importing module's package
                base = module_name(path).split(".")
                base = base[: len(base) - node.level + (path.name == "__init__.py")]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            found.append((node.lineno, module))
            found += [(node.lineno, f"{module}.{alias.name}") for alias in node.names]
    return found


def violations(path: Path, source: str | None = None) -> list[str]:
    """Every import of the file at ``path`` (or of ``source`` as if it were there) its package forbids."""
    name = module_name(path)
    rules = [bad for owner, bad in FORBIDDEN.items() if name == owner or name.startswith(owner + ".")]
    out = []
    for line, imported in imported_modules(path, source):
        for bad in (b for rule in rules for b in rule):
            if imported == bad or imported.startswith(bad + "."):
                out.append(f"{path.relative_to(PACKAGE.parent)}:{line} imports {imported} ({bad} is "
                           f"forbidden in {name.rsplit('.', 1)[0] if '.' in name else name})")
    return out


def test_every_module_keeps_the_layout_contract():
    modules = sorted(PACKAGE.rglob("*.py"))
    found = [line for path in modules for line in violations(path)]
    assert len(modules) > 100 and not found, "\n".join(found)


def test_every_contracted_package_exists():
    for owner in FORBIDDEN:
        assert (PACKAGE.parent / owner.replace(".", "/") / "__init__.py").is_file(), owner


def test_contract_catches_a_forbidden_import():
    """The check itself can fail: an estimator module importing the truth is reported."""
    found = violations(PACKAGE / "estimator" / "probe.py", "from testbed.truth.true_robot import TrueRobot\n")
    assert found and "testbed.truth" in found[0] and "probe.py:1 " in found[0]


def test_contract_follows_relative_and_nested_imports():
    source = "import numpy\n\n\ndef f():\n    from ...truth import statics\n"
    found = violations(PACKAGE / "planning" / "planners" / "probe.py", source)
    assert len(found) == 2 and "probe.py:5 imports testbed.truth" in found[0]


def test_truth_may_read_the_model_file_but_not_the_estimator():
    path = PACKAGE / "truth" / "probe.py"
    assert not violations(path, "from testbed.robot.robot_model import load_robot\n")
    assert violations(path, "from testbed.estimator.serial_chain import SerialChain\n")


def test_the_cell_may_read_the_robot_and_the_scenario_but_neither_side():
    path = PACKAGE / "cell" / "probe.py"
    assert not violations(path, "from testbed.robot.robot_model import load_robot\n"
                                "from testbed.scenario.cell_spec import CellSpec\n")
    assert violations(path, "from testbed.truth.true_robot import TrueRobot\n")
    assert violations(path, "from testbed.estimator.serial_chain import SerialChain\n")
    assert violations(PACKAGE / "scenario" / "probe.py", "from testbed.cell import CellModel\n")


def test_the_scenario_reads_without_the_estimator_and_the_resolution_reads_it():
    """No exception is written down: the scenario may not import the estimator's minimal set, the
    resolution may; the truth may take the resolved scenario's data but not the resolution."""
    for path in (PACKAGE / "scenario" / "scenario.py", PACKAGE / "scenario" / "selection.py"):
        found = violations(path, "from testbed.estimator.minimal_set import identifiable_set\n")
        assert found and "testbed.estimator is forbidden in testbed.scenario" in found[0]
    resolution = PACKAGE / "resolution" / "resolve.py"
    assert not violations(resolution, "from testbed.estimator.minimal_set import minimal_of\n"
                                      "from testbed.scenario.scenario import Scenario\n")
    assert violations(resolution, "from testbed.truth.true_robot import TrueRobot\n")
    assert violations(resolution, "from testbed.planning.problem import PlanningProblem\n")
    truth = PACKAGE / "truth" / "probe.py"
    assert not violations(truth, "from testbed.scenario.scenario_on_robot import ScenarioOnRobot\n")
    found = violations(truth, "from testbed.resolution import resolve\n")
    assert found and "probe.py:1 imports testbed.resolution" in found[0]
    assert violations(PACKAGE / "estimator" / "probe.py", "import testbed.resolution.resolve\n")

