"""Train the scene task's learned segmenter alone (the one `experiment=scene_clutter` trains first and
caches by its settings), and print its folder and validation figures:

    OMP_NUM_THREADS=2 python scripts/train_segmenter.py
    OMP_NUM_THREADS=2 python scripts/train_segmenter.py task.runner.segmentation.learned.max_epochs=2

Arguments are Hydra overrides of `train.py task=scene`. A second run with the same settings trains nothing.
Score the folder with `scripts/clutter_baseline.py N train-randomized learned:FOLDER`.
"""

from __future__ import annotations

import json
import sys

from graspkit.root import REPO_ROOT
from graspkit.errors import run_cli


def main(argv=None) -> None:
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    import graspkit.config  # noqa: F401  (resolvers)
    from graspkit.tasks.scene.segmenter import CARD, trained_segmenter

    overrides = list(sys.argv[1:] if argv is None else argv)
    from omegaconf import open_dict

    with initialize_config_dir(config_dir=str(REPO_ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=["task=scene", "logger=none", *overrides])
    with open_dict(cfg):  # no Hydra run folder here: the trainer's root is the segmenter's own folder
        cfg.paths.output_dir = str(REPO_ROOT / "logs" / "train_segmenter")
    learned = OmegaConf.to_container(cfg.task.runner.segmentation.learned, resolve=True)
    folder = trained_segmenter(learned)
    card = json.loads((folder / CARD).read_text())
    print(folder)
    print(json.dumps(card.get("validation", {}), indent=2))


if __name__ == "__main__":
    run_cli(main)
