"""Where a grasp2d net's quality maps peak after its final fit (the collapse check's figure).

    python scripts/final_fit_peaks.py [MODEL] [SEED] [key=value ...]    (default ggcnn2 0)

Fits MODEL on every Cornell image of the default data, as the export's final fit does, and prints
how many distinct peak pixels its quality maps have over those images, the commonest pixel's share
and what graspkit.tasks.grasp2d.runner.collapsed says of them.
"""

import sys

from pathlib import Path

import numpy as np
import torch
from hydra import compose, initialize_config_dir
from omegaconf import open_dict

import graspkit.config  # noqa: F401  (config resolvers)
from graspkit.model_factory import build_model
from graspkit.tasks.grasp2d.runner import collapsed
from graspkit.training import instantiate_datamodule

ROOT = Path(__file__).resolve().parent.parent


def main(model: str = "ggcnn2", seed: str = "0", *overrides: str) -> None:
    torch.set_num_threads(2)
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=["task=grasp2d", f"model={model}", "logger=none", f"seed={seed}", *overrides])
    with open_dict(cfg):
        cfg.paths.output_dir = str(ROOT / "logs" / "final_fit_peaks")
    dm = instantiate_datamodule(cfg)
    dm.setup()
    est = build_model(cfg, dm).final().fit(dm.inputs, dm.targets)
    quality = est.predict_outputs(dm.inputs)["maps"][:, 0]
    peaks = quality.reshape(len(quality), -1).argmax(axis=1)
    _, counts = np.unique(peaks, return_counts=True)
    print(f"{model} seed {seed}: {len(counts)} distinct peak pixels over {len(quality)} images, the commonest on "
          f"{counts.max() / len(quality):.0%}; collapsed: {collapsed(quality) or 'no'}")


if __name__ == "__main__":
    main(*sys.argv[1:])
