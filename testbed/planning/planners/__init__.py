"""The planners, one module each, and the registry the command line uses (name -> class)."""

from testbed.errors import PlanningError
from testbed.planning.planners.exchange import Exchange
from testbed.planning.planners.genetic import GeneticAlgorithm
from testbed.planning.planners.hybrid import Hybrid
from testbed.planning.planners.multistart_gradient import MultistartGradient
from testbed.planning.planners.planner import Planner
from testbed.planning.planners.random_search import RandomSearch
from testbed.planning.planners.repetition import Repetition, factorization_table

PLANNERS: dict[str, type[Planner]] = {
    cls.name: cls
    for cls in (RandomSearch, MultistartGradient, GeneticAlgorithm, Hybrid, Exchange, Repetition)
}


def get_planner(name: str) -> type[Planner]:
    try:
        return PLANNERS[name]
    except KeyError:
        raise PlanningError(
            f"unknown planner '{name}'; choose one of {', '.join(PLANNERS)}"
        ) from None


__all__ = ["PLANNERS", "Planner", "get_planner", "factorization_table", "Exchange",
           "GeneticAlgorithm", "Hybrid", "MultistartGradient", "RandomSearch", "Repetition"]
