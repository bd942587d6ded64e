"""Linear probe of the pretrained backbone on a scene dataset: frozen EfficientNet-Lite0 pooled
features (of each crop and its mirror image) + logistic regression, on the paper protocol's
splits. The baseline a fine-tuned crop_cnn has to beat.

    python scripts/linear_probe.py caltech_objects --sizes 128 224
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import torch  # noqa: E402
from hydra import compose, initialize_config_dir  # noqa: E402
from hydra.utils import instantiate  # noqa: E402
from omegaconf import open_dict  # noqa: E402
from sklearn.linear_model import LogisticRegression  # noqa: E402

import graspkit.config  # noqa: E402,F401  (resolvers)
from datamodules.preprocessing import encode_rgb  # noqa: E402
from graspkit.training import instantiate_datamodule  # noqa: E402
from models import backbones  # noqa: E402


def features(net, norm, images, size: int, flip: bool) -> np.ndarray:
    out = []
    with torch.no_grad():
        for i in range(0, len(images), 32):
            x = torch.from_numpy(encode_rgb(images[i:i + 32], size, keep_aspect=True))
            out.append(net(norm(torch.flip(x, dims=[3]) if flip else x)))
    return torch.cat(out).numpy()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("data", help="a scene data config: caltech_objects or trashnet")
    ap.add_argument("--sizes", type=int, nargs="+", default=[224], help="input sides (pixels)")
    ap.add_argument("--repeats", type=int, default=5, help="splits of the paper protocol")
    args = ap.parse_args()
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=["task=scene", f"data={args.data}", f"task.protocol.n_repeats={args.repeats}"])
    with open_dict(cfg):
        cfg.paths.output_dir = str(ROOT / "logs" / "linear_probe")
    dm = instantiate_datamodule(cfg)
    dm.setup()
    y = np.asarray(dm.labels)
    net, norm = backbones.classifier("efficientnet_lite0", num_classes=0).eval(), backbones.normalizer("efficientnet_lite0")
    for size in args.sizes:
        f, f_flip = features(net, norm, dm.inputs, size, False), features(net, norm, dm.inputs, size, True)
        accs = []
        for split in instantiate(cfg.task.protocol).splits(y):
            clf = LogisticRegression(max_iter=3000).fit(np.concatenate([f[split.train], f_flip[split.train]]),
                                                        np.concatenate([y[split.train]] * 2))
            accs.append(float((clf.predict(f[split.test]) == y[split.test]).mean()))
        print(f"{args.data} {size}px linear probe: {np.mean(accs):.3f} (splits {', '.join(f'{a:.3f}' for a in accs)}; "
              f"torch threads {torch.get_num_threads()})")


if __name__ == "__main__":
    main()
