"""kns-ompl: KNS path shortening, APF planners, FCL collision checking and benchmarks for OMPL 2.x.

The names below load on first use (PEP 562), so ``import kns_ompl`` costs
no OMPL, FCL or numba import until a name that needs it is used.
"""

from __future__ import annotations

import importlib

from .errors import ConfigError, KnsError, PathError, PlanningError, ScenarioError

#: Public name -> submodule defining it.
_LAZY = {
    "Scenario": ".scenario", "load_scenario": ".scenario", "builtin_scenarios": ".scenario",
    "World": ".collision",
    "ExactMotionValidator": ".motion_validator",
    "FclStateValidityChecker": ".ompl_adapter", "OmplProblem": ".ompl_adapter", "make_problem": ".ompl_adapter",
    "path_to_array": ".ompl_adapter", "array_to_path": ".ompl_adapter", "seed_ompl": ".ompl_adapter",
    "GridAPF": ".planners", "ContinuousAPF": ".planners", "make_planner": ".planners", "allocator": ".planners",
    "planner_names": ".planners",
    "PlanResult": ".planning", "plan": ".planning", "solve": ".planning",
    "load_mesh": ".meshes", "load_cfg": ".omplapp", "RigidScenario": ".rigid_scenario", "RigidWorld": ".rigid_world",
}

__all__ = [
    "Scenario", "load_scenario", "builtin_scenarios",
    "World",
    "RigidScenario", "RigidWorld", "load_cfg", "load_mesh",
    "FclStateValidityChecker", "ExactMotionValidator", "OmplProblem", "make_problem", "path_to_array", "array_to_path", "seed_ompl",
    "GridAPF", "ContinuousAPF", "make_planner", "allocator", "planner_names",
    "PlanResult", "plan", "solve",
    "KnsError", "ScenarioError", "ConfigError", "PathError", "PlanningError",
]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
