"""3D task speed: render + reconstruct seconds per capture (90 and 180 degree sweeps), PointNet
training samples/s and inference clouds/s at 1024 points, batch 32 (eager and ONNX Runtime).

    python benchmarks/shape3d_benchmark.py
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from common import ROOT, onnx_session_for, report

import torch  # noqa: E402

from perception.reconstruction import reconstruct  # noqa: E402
from models.pointnet import PointNetModule  # noqa: E402
from perception.cloud_segmentation import SegmentationConfig  # noqa: E402
from perception.registration import RegistrationConfig  # noqa: E402
from perception.render import CaptureConfig, load_mesh, render_capture  # noqa: E402


def main() -> None:
    mesh = load_mesh(ROOT / "data" / "ycb_meshes" / "006_mustard_bottle.ply")
    rows = []
    for sweep, views in ((90, 4), (180, 7)):
        cfg = CaptureConfig(sweep_deg=sweep, n_views=views)
        t = time.perf_counter()
        render_capture(mesh, cfg, seed=0)
        render_s = time.perf_counter() - t
        t = time.perf_counter()
        reconstruct(mesh, cfg, RegistrationConfig(), SegmentationConfig(), seed=0)
        rows.append((f"capture {sweep} deg, {views} views: render / render+reconstruct",
                     f"{render_s:.2f} s / {time.perf_counter() - t:.2f} s"))
    torch.manual_seed(0)
    module = PointNetModule(8)
    x, y = torch.rand(32, 1024, 3), torch.randint(0, 8, (32,))
    opt = torch.optim.AdamW(module.parameters(), 1e-3)
    module.train()
    for i in range(6):
        if i == 1:
            t = time.perf_counter()
        loss = torch.nn.functional.cross_entropy(module(module.augment(x)), y)
        opt.zero_grad()
        loss.backward()
        opt.step()
    train_sps = 32 * 5 / (time.perf_counter() - t)
    inf = module.inference_module()
    with torch.no_grad():
        inf(x)
        t = time.perf_counter()
        for _ in range(5):
            inf(x)
        eager_cps = 32 * 5 / (time.perf_counter() - t)
    with tempfile.TemporaryDirectory() as tmp:
        sess = onnx_session_for(inf, x[:2], "points", "probabilities", Path(tmp))
        sess.run(None, {"points": x.numpy()})
        t = time.perf_counter()
        for _ in range(5):
            sess.run(None, {"points": x.numpy()})
        ort_cps = 32 * 5 / (time.perf_counter() - t)
    params = sum(p.numel() for p in module.parameters())
    rows += [(f"PointNet ({params:,} params) training, 1024 pts, batch 32", f"{train_sps:.0f} samples/s"),
             ("PointNet inference eager, 1024 pts, batch 32", f"{eager_cps:.0f} clouds/s"),
             ("PointNet inference ONNX Runtime, 1024 pts, batch 32", f"{ort_cps:.0f} clouds/s")]
    report(f"3D grasp typing, torch threads {torch.get_num_threads()}", rows)


if __name__ == "__main__":
    main()
