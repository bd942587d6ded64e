"""Scene task speed: segmentation ms per 640x480 image (the paper's edges; the depth variant as
configured, with the table workspace and touching-object split, on the real table captures and
on rendered cluttered tables; and the plain connected-components depth variant),
the learned segmenter (ONNX Runtime: encoding, net, decoding; the newest trained one in
.cache/segmenter, else the configured net untrained, which times the same), BoVW ms per crop, and crops/s of the crop CNNs (the pretrained EfficientNet-Lite0 at 224 px
and the from-scratch net at 64 px; eager and ONNX Runtime, one crop and batches of 16); then the
profile of a whole scene parse (`predict`'s stages, p50 / p95 ms) on the 10 real table captures and on
8 rendered 8-object clutter captures, with the crop CNN export of the serving benchmark.

    python benchmarks/scene_benchmark.py [--profile-only | --crops-only]
"""

from __future__ import annotations

import glob
import sys
import tempfile
import time
from pathlib import Path

from common import ROOT, onnx_session_for, per_call_ms, report

import numpy as np  # noqa: E402
import torch  # noqa: E402

from datamodules.image_folders import load_image_folders  # noqa: E402
from datamodules.scene import images_to_tensor  # noqa: E402
from models.crop_cnn import CropCNNModule  # noqa: E402
from models.scene_bovw import BoVWClassifier  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402
from perception.clutter import load_meshes, render_clutter  # noqa: E402
from perception.segmentation import DepthSegmenter, EdgeSegmenter  # noqa: E402


def main() -> None:
    if "--crops-only" in sys.argv:
        return crop_speeds()
    if "--profile-only" not in sys.argv:
        speeds()
    profile()


def crop_speeds() -> None:
    """The pretrained crop CNN's ONNX model at each input size, with and without the flip TTA,
    fp32 and static INT8 (graspkit.quantize, calibrated on 64 TrashNet crops): crops/s one at a
    time and in one batch of 8 (a scene's crops go through one run). Speed does not depend on
    the weights, so the net is the untrained head on the ImageNet backbone."""
    from graspkit.export import onnx_session
    from graspkit.quantize import quantize_onnx

    data = load_image_folders(ROOT / "data" / "trashnet_subset")
    crops = list(data.images[::max(1, len(data.images) // 64)][:64])
    rows = []
    for size, tta in ((224, True), (224, False), (160, False), (128, False)):
        inf = CropCNNModule(3, backbone="efficientnet_lite0", tta_flip=tta).eval().inference_module()
        one, eight = images_to_tensor(crops[:1], size), images_to_tensor(crops[:8], size)
        with tempfile.TemporaryDirectory() as tmp:
            sess = onnx_session_for(inf, one, "images", "probabilities", Path(tmp))
            quantize_onnx(Path(tmp) / "model.onnx", Path(tmp) / "model.int8.onnx", images_to_tensor(crops, size).numpy())
            int8 = onnx_session(Path(tmp), "model.int8.onnx")
            for precision, session in (("fp32", sess), ("int8", int8)):
                ms1 = per_call_ms(lambda: session.run(None, {"images": one.numpy()}), n=30)
                ms8 = per_call_ms(lambda: session.run(None, {"images": eight.numpy()}), n=10) / 8
                rows.append((f"crop CNN, EfficientNet-Lite0 {size}px, {'flip TTA' if tta else 'no TTA'}, {precision}",
                             f"{1000 / ms1:.0f} crops/s one at a time, {1000 / ms8:.0f} in a batch of 8"))
    report(f"crop classification (ONNX Runtime), torch threads {torch.get_num_threads()}", rows)


def profile() -> None:
    """ms per stage of ScenePredictor.predict (the segmenter's stages, crops, classification,
    region properties, grasp and collision check), p50 / p95 over captures (3 calls each)."""
    from serving_benchmark import export_for

    from graspkit.tasks.scene.predictor import ScenePredictor
    from perception.clutter import ClutterConfig, mesh_split
    from perception.grasp_pose import CameraConfig

    predictor = ScenePredictor(export_for("scene"))
    caps = [np.load(p) for p in sorted(glob.glob(str(ROOT / "data" / "rgbd_tabletop" / "*.npz")))]
    meshes = load_meshes(sorted((ROOT / "data" / "ycb_meshes").glob("*.ply")))
    test = {k: meshes[k] for k in mesh_split(meshes)["test"]}
    eight = ClutterConfig(min_objects=8, max_objects=8)
    tables = [render_clutter(test, eight, seed=1000 + k) for k in range(8)]
    rows = []
    for name, inputs in (("real table captures", [(c["rgb"], c["depth"], c["K"]) for c in caps]),
                         ("rendered 8-object clutter", [(c.rgb, c.depth, c.K) for c in tables])):
        runs = []
        for rgb, depth, K in inputs:
            camera = CameraConfig.from_dict({"K": K, "T_base_camera": np.eye(4)})
            predictor.predict(rgb, depth, camera)  # warm
            for _ in range(3):
                t: dict = {}
                started = time.perf_counter()
                predictor.predict(rgb, depth, camera, timings=t)
                t["whole parse"] = 1000 * (time.perf_counter() - started)
                runs.append(t)
        for stage in dict.fromkeys(k for r in runs for k in r):
            ms = np.array([r.get(stage, 0.0) for r in runs])
            rows.append((f"{name}: {stage}", f"p50 {np.median(ms):.1f} ms, p95 {np.percentile(ms, 95):.1f} ms"))
    report(f"scene parse profile (ScenePredictor.predict), torch threads {torch.get_num_threads()}", rows)


def speeds() -> None:
    caps = [np.load(p) for p in sorted(glob.glob(str(ROOT / "data" / "rgbd_tabletop" / "*.npz")))]
    settings = OmegaConf.to_container(OmegaConf.load(ROOT / "conf" / "task" / "scene.yaml").runner.segmentation.depth)
    edge, plain, depth = EdgeSegmenter(), DepthSegmenter(), DepthSegmenter(**{**settings, "seed": 0})
    edge_ms = np.median([per_call_ms(lambda c=c: edge(c["rgb"]), n=5) for c in caps])
    plain_ms = np.median([per_call_ms(lambda c=c: plain(c["rgb"], c["depth"], c["K"]), n=3) for c in caps])
    depth_ms = np.median([per_call_ms(lambda c=c: depth(c["rgb"], c["depth"], c["K"]), n=3) for c in caps])
    meshes = load_meshes(sorted((ROOT / "data" / "ycb_meshes").glob("*.ply")))
    tables = [render_clutter(meshes, seed=1000 + k) for k in range(5)]
    clutter_ms = np.median([per_call_ms(lambda c=c: depth(c.rgb, c.depth, c.K), n=3) for c in tables])
    learned, which = learned_segmenter()
    learned_ms = np.median([per_call_ms(lambda c=c: learned(c["rgb"], c["depth"], c["K"]), n=5) for c in caps])
    learned_clutter_ms = np.median([per_call_ms(lambda c=c: learned(c.rgb, c.depth, c.K), n=5) for c in tables])
    net_input = np.zeros((1, 6, 240, 320), np.float32)
    net_ms = per_call_ms(lambda: learned.run(net_input), n=10)
    data = load_image_folders(ROOT / "data" / "trashnet_subset")
    idx = np.arange(0, len(data.labels), 3)
    bovw = BoVWClassifier(vocabulary_size=200).fit(data.images[idx], data.labels[idx])
    crop = data.images[1]
    bovw_ms = per_call_ms(lambda: bovw.predict_proba([crop]), n=20)
    cnn_rows = []
    for name, kwargs, size in (("EfficientNet-Lite0", dict(backbone="efficientnet_lite0"), 224),
                               ("from scratch", dict(backbone="scratch"), 64)):
        inf = CropCNNModule(3, **kwargs).eval().inference_module()
        one, batch = images_to_tensor([crop], size), images_to_tensor([crop] * 16, size)
        with torch.no_grad():
            eager_ms = per_call_ms(lambda: inf(images_to_tensor([crop], size)), n=20)
            eager_b = per_call_ms(lambda: inf(batch), n=5) / 16
        with tempfile.TemporaryDirectory() as tmp:
            sess = onnx_session_for(inf, one, "images", "probabilities", Path(tmp))
            ort_ms = per_call_ms(lambda: sess.run(None, {"images": images_to_tensor([crop], size).numpy()}), n=30)
            ort_b = per_call_ms(lambda: sess.run(None, {"images": batch.numpy()}), n=10) / 16
        cnn_rows += [(f"crop CNN, {name} {size}px, eager (flip TTA)", f"{1000 / eager_ms:.0f} crops/s one at a time, "
                      f"{1000 / eager_b:.0f} crops/s in batches of 16"),
                     (f"crop CNN, {name} {size}px, ONNX Runtime (flip TTA)", f"{1000 / ort_ms:.0f} crops/s one at a time, "
                      f"{1000 / ort_b:.0f} crops/s in batches of 16")]
    report(f"scene parsing, torch threads {torch.get_num_threads()}", [
        ("segmentation, paper's edges, 640x480", f"{edge_ms:.1f} ms/image"),
        ("segmentation, depth variant as configured, real table captures 640x480", f"{depth_ms:.1f} ms/image"),
        ("segmentation, depth variant as configured, rendered cluttered tables 640x480", f"{clutter_ms:.1f} ms/image"),
        ("segmentation, plain depth variant (connected components), 640x480", f"{plain_ms:.1f} ms/image"),
        (f"segmentation, learned ({which}), real table captures 640x480", f"{learned_ms:.1f} ms/image "
         f"(the net alone at 320x240: {net_ms:.1f} ms)"),
        (f"segmentation, learned ({which}), rendered cluttered tables 640x480", f"{learned_clutter_ms:.1f} ms/image"),
        ("BoVW (dense SIFT, 200 words) per crop", f"{bovw_ms:.1f} ms"),
        *cnn_rows,
    ])


def learned_segmenter():
    """The newest trained segmenter in .cache/segmenter, else the configured net untrained."""
    from graspkit.tasks.scene.segmenter import load_segmenter
    from models.instance_seg import InstanceSegModule
    from perception.instance_seg import LearnedSegmenter

    found = sorted(glob.glob(str(ROOT / ".cache" / "segmenter" / "*" / "segmenter.onnx")), key=lambda p: Path(p).stat().st_mtime)
    if found:
        return load_segmenter(Path(found[-1]).parent), "trained"
    cfg = OmegaConf.load(ROOT / "conf" / "task" / "scene.yaml").runner.segmentation.learned.module
    net = InstanceSegModule(6, base=int(cfg.base), depth=int(cfg.depth)).eval().net
    from graspkit.export import onnx_session, save_onnx

    tmp, axes = Path(tempfile.mkdtemp()), {0: "batch", 2: "height", 3: "width"}
    sess = onnx_session(tmp, save_onnx(net, torch.zeros(1, 6, 240, 320), tmp, "inputs", "maps", {"inputs": axes, "maps": axes}))
    return LearnedSegmenter(lambda x: sess.run(None, {"inputs": x})[0], "rgbd", 2), "untrained"


if __name__ == "__main__":
    main()
