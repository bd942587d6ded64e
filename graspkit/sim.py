"""The physics benchmark as a library (docs/planner_api.md):

    import graspkit.sim
    result = graspkit.sim.run(my_planner, protocol="vgn", scene="packed", rounds=20, seed=0)
    result.metrics["gsr"], result.metrics["dr"], result.records   # what simulate.py writes

`my_planner` is an object with `name`, `view` and `plan(sensor, rng)`, a function of the
observation, a registry name (`antipodal`, `highest`, `random:8`, `scorer`, ...), an import path
(`my_pkg.my_module:MyPlanner`) or an export folder. A planner returns `Grasp`s best first, in the
world frame, each posed at the middle of the finger pads (z approach, x closing).
"""

from graspkit.tasks.sim.benchmark import Result, benchmark, run  # noqa: F401
from graspkit.tasks.sim.planners import register_planner, resolve_planner  # noqa: F401
from sim.types import Grasp, Planner, SensorInput, valid_points, world_cloud  # noqa: F401
from sim.worlds import WORLDS, WorldKind, register_world  # noqa: F401

__all__ = ["run", "benchmark", "Result", "Grasp", "SensorInput", "Planner", "register_planner", "resolve_planner",
           "register_world", "WorldKind", "WORLDS", "valid_points", "world_cloud"]
