"""``python -m testbed <command>``: the testbed's command-line tools, one module per command.

Each command lives in ``testbed/cli/<command>.py`` (the campaign in ``testbed/campaign``, which
``python -m testbed.campaign`` runs too) and exposes ``main(argv) -> int``; heavy imports stay
inside the command that needs them.
"""

from __future__ import annotations

import importlib
import sys

from testbed.cli.common import reports_errors

COMMANDS = {
    "measure": "simulate tracker measurements of a plan on a perturbed, compliant robot",
    "identify": "identify the parameters from measurements (simulated or from a real tracker)",
    "predict": "the identified model's SMR positions at any poses, in the base or tracker frame",
    "validate": "Monte-Carlo check of a plan's predicted accuracy rho0 at the test pose",
    "plan": "choose measurement poses (and loads) with one of the planners",
    "render": "render the poses of a plan offscreen to PNG files and a contact sheet",
    "parameters": "list the parameters, the minimal identifiable set and what merges into what",
    "check": "check every pose of a plan against the work cell: collisions, line of sight, SMR angle",
    "export-program": "the plan as a robot program: a measuring tour checked in the cell, as KRL or CSV",
    "export-model": "the identified robot as a model file: MJCF with its scene, or URDF",
    "compensate": "the controller angles that put the calibrated robot on target positions",
    "campaign": "the whole loop: plan, measure, identify, validate, render and report",
}
MODULES = {"campaign": "testbed.campaign.__main__"}  # the others: testbed.cli.<command>


@reports_errors
def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        _usage(sys.stdout)
        return 0 if argv else 2
    command, rest = argv[0], argv[1:]
    if command not in COMMANDS:
        print(f"testbed: unknown command '{command}'", file=sys.stderr)
        _usage(sys.stderr)
        return 2
    module = importlib.import_module(MODULES.get(command, f"testbed.cli.{command.replace('-', '_')}"))
    return module.main(rest)


def _usage(stream) -> None:
    print("usage: python -m testbed <command> [options]   (python -m testbed <command> -h)", file=stream)
    print("\ncommands:", file=stream)
    width = max(map(len, COMMANDS))
    for name, text in COMMANDS.items():
        print(f"  {name:<{width}} {text}", file=stream)


if __name__ == "__main__":
    sys.exit(main())
