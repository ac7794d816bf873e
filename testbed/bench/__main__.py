"""``python -m testbed.bench <topic> [options]``: print the figures the README records."""

from __future__ import annotations

import importlib
import sys

from testbed.cli.common import reports_errors

TOPICS = {
    "kinematics": "SMR positions and identification Jacobians per second (one core)",
    "measure": "loaded measurements per second: static solve and physics settle (one core)",
    "criterion": "rho0 evaluations per second and a 1,000-trial Monte-Carlo validation",
    "planners": "every planner on the geometric scenario next to Wu et al.'s Tables 1-3",
    "cell": "cell checks (collisions, line of sight, SMR acceptance) per second, one core and threads",
    "compensation": "the true robot at compensated commands against the identified covariance",
    "collisions": "the robot's own collision checks (its links, the floor) per second, one core",
    "planned-poses": "every planner's poses against the collision clearance, the steps, repeats",
    "margins": "a cell plan in 1,000 drawn truths beside the probability its margins promise",
}


@reports_errors
def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] not in TOPICS:
        print("usage: python -m testbed.bench {" + ",".join(TOPICS) + "} [options]", file=sys.stderr)
        for name, text in TOPICS.items():
            print(f"  {name:<11} {text}", file=sys.stderr)
        return 2
    return importlib.import_module(f"testbed.bench.{argv[0].replace('-', '_')}").main(argv[1:])


if __name__ == "__main__":
    sys.exit(main())
