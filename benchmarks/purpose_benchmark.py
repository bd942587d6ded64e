"""Purpose-map task speed: Saxena feature extraction images/s at 640x480, GLM and heatmap-CNN
inference ms per 300x300 image (eager and ONNX Runtime), CNN training seconds per epoch; the
heatmap CNN on the pretrained EfficientNet-Lite0 encoder (160 px input) beside the one
trained from scratch (64 px), each at its config's input size.

    python benchmarks/purpose_benchmark.py
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from common import ROOT, onnx_session_for, per_call_ms, report

import cv2  # noqa: E402
import lightning as L  # noqa: E402
import torch  # noqa: E402

from datamodules.purpose import PurposeDataModule, encode_images  # noqa: E402
from graspkit.model_factory import quiet_lightning  # noqa: E402
from models.heatmap_cnn import HeatmapCNNModule  # noqa: E402
from models.purpose_classical import GraspGLM  # noqa: E402
from perception.texture_features import CellFeatures  # noqa: E402


def main() -> None:
    quiet_lightning()
    dm = PurposeDataModule(str(ROOT / "data" / "umd_i" / "UMD_i.zip"))
    dm.setup()
    vga = [cv2.resize(im, (640, 480)) for im in dm.inputs[:32]]
    bank = CellFeatures()
    bank.batch(vga[:2])
    t = time.perf_counter()
    bank.batch(vga)
    per_image = (time.perf_counter() - t) / len(vga)
    single = per_call_ms(lambda: bank(vga[0]), n=10)
    glm = GraspGLM().fit(dm.inputs[:40], dm.targets[:40])
    img300 = cv2.resize(dm.inputs[0], (300, 300))
    glm_ms = per_call_ms(lambda: glm.predict_outputs([img300]), n=10)

    cnn_rows = []
    for name, kwargs, size in (("EfficientNet-Lite0 U-Net", dict(backbone="efficientnet_lite0"), 160),
                               ("from-scratch U-Net", dict(backbone="scratch", base=8), 64)):
        torch.manual_seed(0)
        module = HeatmapCNNModule(**kwargs)
        dm.image_size = size
        dm.set_fold(dm.inputs, dm.targets)
        trainer = L.Trainer(max_epochs=2, accelerator="cpu", logger=False, enable_checkpointing=False,
                            enable_progress_bar=False, enable_model_summary=False)
        t = time.perf_counter()
        trainer.fit(module, datamodule=dm)
        epoch_s = (time.perf_counter() - t) / 2
        inf = module.inference_module()
        with torch.no_grad():
            eager_ms = per_call_ms(lambda: inf(encode_images([img300], size)), n=20)
        with tempfile.TemporaryDirectory() as tmp:
            sess = onnx_session_for(inf, encode_images([img300], size), "images",
                                    ["purposes", "grasp_maps", "regions"], Path(tmp))
            ort_ms = per_call_ms(lambda: sess.run(None, {"images": encode_images([img300], size).numpy()}), n=30)
        params = sum(p.numel() for p in module.parameters())
        cnn_rows += [(f"{name} ({params:,} params, {size}px) eager, 300x300 image", f"{eager_ms:.2f} ms/image"),
                     (f"{name} ONNX Runtime, 300x300 image", f"{ort_ms:.2f} ms/image"),
                     (f"{name} training, {len(dm.inputs)} images, batch {dm.batch_size}", f"{epoch_s:.2f} s/epoch")]
    report(f"purpose maps, torch threads {torch.get_num_threads()}", [
        ("feature extraction, 640x480, batch of 32", f"{1 / per_image:.0f} images/s ({1000 * per_image:.1f} ms/image)"),
        ("feature extraction, 640x480, one image", f"{single:.1f} ms"),
        ("GLM inference, 300x300 (features + 6 GLMs)", f"{glm_ms:.1f} ms/image"),
        *cnn_rows,
    ])


if __name__ == "__main__":
    main()
