"""How long the learned segmenter's recipe (conf/task/scene.yaml, segmentation.learned) takes:
render seconds per scene and training milliseconds per image-epoch, for a few scenes of its data
at a given stride and crop, with the matmul reference:

    OMP_NUM_THREADS=2 python benchmarks/segmenter_training_speed.py 96 4          # whole images, stride 4
    OMP_NUM_THREADS=2 python benchmarks/segmenter_training_speed.py 32 2 160,224  # 160 x 224 crops, stride 2

The renders go to a temporary folder, so every run renders (and times) them afresh.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def main() -> None:
    import lightning as L
    import torch
    from hydra.utils import instantiate

    from graspkit.environment import matmul_gflops
    from perception.instance_seg import INPUTS

    usage = "usage: segmenter_training_speed.py SCENES STRIDE [CROP_H,CROP_W] (whole numbers)"
    try:
        scenes, stride = int(sys.argv[1]), int(sys.argv[2])
        crop = [int(v) for v in sys.argv[3].split(",")] if len(sys.argv) == 4 else None
    except (IndexError, ValueError):
        sys.exit(usage)
    if len(sys.argv) > 4 or scenes < 1 or stride < 1 or (crop is not None and len(crop) != 2):
        sys.exit(usage)
    learned = yaml.safe_load((ROOT / "conf" / "task" / "scene.yaml").read_text())["runner"]["segmentation"]["learned"]
    with tempfile.TemporaryDirectory() as cache:
        data = {**learned["data"], "meshes_dir": str(ROOT / "data" / "ycb_meshes"), "seed": 0, "scenes": scenes,
                "val_scenes": 8, "stride": stride, "crop": crop, "cache_dir": cache}
        t = time.perf_counter()
        dm = instantiate(data)
        dm.setup()
        render = time.perf_counter() - t
        module = instantiate(dict(learned["module"]), in_channels=INPUTS[dm.inputs])
        trainer = L.Trainer(max_epochs=2, accelerator="cpu", devices=1, logger=False, enable_checkpointing=False,
                            enable_model_summary=False, enable_progress_bar=False, num_sanity_val_steps=0,
                            limit_val_batches=0)
        t = time.perf_counter()
        trainer.fit(module, datamodule=dm)
        fit = time.perf_counter() - t
    print(f"renders {tuple(dm.train_x.shape)}: {render / (scenes + 8):.2f} s / scene ({dm.n_jobs} jobs); "
          f"training: {1000 * fit / (2 * scenes):.0f} ms / image-epoch ({torch.get_num_threads()} threads, "
          f"{'whole images' if crop is None else f'{crop[0]} x {crop[1]} crops'}); "
          f"reference: 2048² fp32 matmul on 2 threads, {matmul_gflops():.0f} GFLOP/s")


if __name__ == "__main__":
    main()
