"""Cornell grasp-map nets, side by side: inference ms per 300x300 RGB input (batch 1, eager
PyTorch and ONNX Runtime), parameters, and training ms per image (one step of 8 at the
config's crop); GR-ConvNet at the configured width (16) and at the paper's (32).

    OMP_NUM_THREADS=2 python benchmarks/grasp2d_benchmark.py [--threads 2]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from common import onnx_session_for, per_call_ms, report

import numpy as np  # noqa: E402
import torch  # noqa: E402

from models.grasp_maps import build_net  # noqa: E402

NETS = (("ggcnn2", "GG-CNN2", {}), ("grconvnet", "GR-ConvNet (width 16, config)", {"channels": 16}),
        ("grconvnet", "GR-ConvNet (width 32, paper)", {"channels": 32}), ("unet", "ours: EfficientNet-Lite0 U-Net", {}))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--crop", type=int, default=176, help="training crop side (data.crop)")
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    x300 = torch.rand(1, 3, 300, 300)
    rows = []
    for arch, label, kw in NETS:
        torch.manual_seed(0)
        net = build_net(arch, 3, **kw)
        params = sum(p.numel() for p in net.parameters())
        batch = torch.rand(8, 3, args.crop, args.crop)
        opt = torch.optim.AdamW(net.parameters(), 1e-3)
        net.train()

        def step():
            opt.zero_grad()
            net(batch).square().mean().backward()
            opt.step()

        train_ms = per_call_ms(step, n=3, warmup=1) / len(batch)
        net.eval()
        with torch.no_grad():
            eager = per_call_ms(lambda: net(x300), n=20)
        with tempfile.TemporaryDirectory() as tmp:
            sess = onnx_session_for(net, x300, "images", "maps", Path(tmp))
            feed = {"images": x300.numpy()}
            ort_ms = per_call_ms(lambda: sess.run(None, feed), n=20)
            np.testing.assert_allclose(sess.run(None, feed)[0], net(x300).detach().numpy(), atol=1e-3)
        rows.append((label, f"{eager:6.1f} ms eager, {ort_ms:6.1f} ms ONNX Runtime per 300x300; "
                            f"{params / 1e6:.2f} M parameters; training {train_ms:.0f} ms per {args.crop}px image"))
    report(f"grasp2d nets ({args.threads} threads, {time.strftime('%Y-%m-%d')})", rows)
    print("  goal: ours <= 30 ms per 300x300 (GG-CNN measured in its paper's setting: 36.6 ms)")


if __name__ == "__main__":
    main()
