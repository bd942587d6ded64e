"""Train and evaluate a model under its task's protocol; returns the optimized metric.

    python train.py                                  # task=text model=text_svm
    python train.py model=text_cnn trainer.max_epochs=10
    python train.py -m experiment=paper_text         # the paper's table (summary.md)
"""

import os

# Hydra re-raises instead of printing its own traceback, so run_cli can report one line.
os.environ.setdefault("HYDRA_FULL_ERROR", "1")

import hydra  # noqa: E402
from omegaconf import DictConfig  # noqa: E402

import graspkit.config  # noqa: E402,F401  (registers the config resolvers)
from graspkit.errors import run_cli  # noqa: E402


@hydra.main(config_path="conf", config_name="train", version_base="1.3")
def main(cfg: DictConfig) -> float:
    from graspkit.training import train

    return run_cli(lambda: train(cfg))


if __name__ == "__main__":
    run_cli(main)
