"""The physics benchmark: planners through simulated clutter removal (graspkit/tasks/sim/bench.py).

    python simulate.py planner=highest scene=pile rounds=10 seed=0
    python simulate.py planner=logs/sim_exports/ggcnn2/export scene=single
    python simulate.py -m experiment=sim_grasp          # the README's table (sim_table.md)
"""

import os

os.environ.setdefault("HYDRA_FULL_ERROR", "1")

import hydra  # noqa: E402
from omegaconf import DictConfig  # noqa: E402

import graspkit.config  # noqa: E402,F401  (registers the config resolvers)
from graspkit.errors import run_cli  # noqa: E402


@hydra.main(config_path="conf", config_name="simulate", version_base="1.3")
def main(cfg: DictConfig) -> float:
    from graspkit.tasks.sim.bench import hydra_job

    return run_cli(lambda: hydra_job(cfg))


if __name__ == "__main__":
    run_cli(main)
