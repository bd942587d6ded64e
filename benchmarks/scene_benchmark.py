"""Scene task speed: segmentation ms per 640x480 image (the paper's edges; the depth variant),
BoVW and crop-CNN ms per crop (eager and ONNX Runtime).

    python benchmarks/scene_benchmark.py
"""

from __future__ import annotations

import glob
import tempfile
from pathlib import Path

from common import ROOT, onnx_session_for, per_call_ms, report

import numpy as np  # noqa: E402
import torch  # noqa: E402

from datamodules.image_folders import load_image_folders  # noqa: E402
from datamodules.scene import images_to_tensor  # noqa: E402
from models.crop_cnn import CropCNNModule  # noqa: E402
from models.scene_bovw import BoVWClassifier  # noqa: E402
from perception.segmentation import DepthSegmenter, EdgeSegmenter  # noqa: E402


def main() -> None:
    caps = [np.load(p) for p in sorted(glob.glob(str(ROOT / "data" / "rgbd_tabletop" / "*.npz")))]
    edge, depth = EdgeSegmenter(), DepthSegmenter()
    edge_ms = np.median([per_call_ms(lambda c=c: edge(c["rgb"]), n=5) for c in caps])
    depth_ms = np.median([per_call_ms(lambda c=c: depth(c["rgb"], c["depth"], c["K"]), n=3) for c in caps])
    data = load_image_folders(ROOT / "data" / "trashnet_subset")
    idx = np.arange(0, len(data.labels), 3)
    bovw = BoVWClassifier(vocabulary_size=200).fit(data.images[idx], data.labels[idx])
    crop = data.images[1]
    bovw_ms = per_call_ms(lambda: bovw.predict_proba([crop]), n=20)
    cnn = CropCNNModule(3).eval()
    inf = cnn.inference_module()
    x = images_to_tensor([crop], 64)
    eager_ms = per_call_ms(lambda: inf(images_to_tensor([crop], 64)), n=50)
    with tempfile.TemporaryDirectory() as tmp:
        sess = onnx_session_for(inf, x, "images", "probabilities", Path(tmp))
        ort_ms = per_call_ms(lambda: sess.run(None, {"images": images_to_tensor([crop], 64).numpy()}), n=50)
    report(f"scene parsing, torch threads {torch.get_num_threads()}", [
        ("segmentation, paper's edges, 640x480", f"{edge_ms:.1f} ms/image"),
        ("segmentation, depth variant, 640x480", f"{depth_ms:.1f} ms/image"),
        ("BoVW (dense SIFT, 200 words) per crop", f"{bovw_ms:.1f} ms"),
        ("crop CNN eager per crop (with flip TTA)", f"{eager_ms:.2f} ms"),
        ("crop CNN ONNX Runtime per crop", f"{ort_ms:.2f} ms"),
    ])


if __name__ == "__main__":
    main()
