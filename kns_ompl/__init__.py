"""kns-ompl: KNS path shortening, APF planners, FCL collision checking and benchmarks for OMPL 2.x."""

from .collision import World
from .errors import ConfigError, KnsError, PathError, PlanningError, ScenarioError
from .motion_validator import ExactMotionValidator
from .ompl_adapter import (FclStateValidityChecker, OmplProblem, array_to_path, make_problem, path_to_array,
                           seed_ompl)
from .planners import ContinuousAPF, GridAPF, allocator, make_planner, planner_names
from .planning import PlanResult, plan, solve
from .scenario import Scenario, builtin_scenarios, load_scenario

__all__ = [
    "Scenario", "load_scenario", "builtin_scenarios",
    "World",
    "FclStateValidityChecker", "ExactMotionValidator", "OmplProblem", "make_problem", "path_to_array", "array_to_path", "seed_ompl",
    "GridAPF", "ContinuousAPF", "make_planner", "allocator", "planner_names",
    "PlanResult", "plan", "solve",
    "KnsError", "ScenarioError", "ConfigError", "PathError", "PlanningError",
]
