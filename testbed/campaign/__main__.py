"""``python -m testbed.campaign``: plan, simulate, identify, validate and report in one command."""

from __future__ import annotations

import sys

STAGES = (
    "plan 12 measurement poses for the geometric scenario with the hybrid planner",
    "simulate the laser-tracker measurements on a perturbed KR 270 in MuJoCo",
    "identify the 9 geometric parameters with pinocchio's nominal model",
    "validate the predicted accuracy rho0 with 1,000 Monte-Carlo trials",
    "render the poses and write the report",
)


def main(argv: list[str] | None = None) -> int:
    print("The campaign will:")
    for number, stage in enumerate(STAGES, 1):
        print(f"  {number}. {stage}")
    print(
        "error: the campaign is not assembled yet; its stages are being built "
        "(see python -m testbed --help for the tools that exist)",
        file=sys.stderr,
    )
    return 1


if __name__ == "__main__":
    sys.exit(main())
