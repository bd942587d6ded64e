"""6-DoF task speed: one plan per observation (the TSDF, the net in ONNX Runtime fp32 and INT8,
VGN's selection) on the example view, and the physics labels' throughput (executed grasps per
second of one process).

    OMP_NUM_THREADS=2 python benchmarks/grasp6d_benchmark.py [--export EXPORT] [--label-scenes 4]

Without --export the net is an untrained VGN of the same shape (the timing does not depend on
its weights; the selection's share does, a little: it runs over the peaks above the threshold).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from common import ROOT, onnx_session_for, per_call_ms, report

import numpy as np  # noqa: E402


def main(argv=None) -> None:
    import torch

    from graspkit.tasks.grasp6d.predictor import Grasp6DPredictor, read_view
    from models.vgn_net import VGNNet
    from perception.grasp6d import DecodeConfig, decode, observation_grid

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--export", help="a grasp6d export (default: an untrained VGN)")
    p.add_argument("--view", default=str(ROOT / "data" / "grasp6d" / "examples" / "packed_train_0.npz"))
    p.add_argument("--label-scenes", type=int, default=4, help="scenes labelled for the throughput (0: skip)")
    p.add_argument("--train", action="store_true", help="also the training speed of VGN's net and the lighter variants")
    args = p.parse_args(argv)
    depth, K, T = read_view(args.view)
    rows = [("TSDF 40^3 from one 640x480 view", f"{per_call_ms(lambda: observation_grid(depth, K, T)):.1f} ms")]
    grid = observation_grid(depth, K, T)
    with tempfile.TemporaryDirectory() as tmp:
        if args.export:
            pred = Grasp6DPredictor(args.export)
            run = pred.volumes
            cfg = pred.decode_cfg
        else:
            torch.manual_seed(0)
            for kernels, head in (((3, 3, 3), 3), ((3, 3, 3), 1)):  # the lighter variants, beside VGN's below
                sess = onnx_session_for(VGNNet(decoder_kernels=kernels, head_kernel=head).eval(),
                                        torch.from_numpy(grid[None, None]), "grids", ["quality", "rotation", "width"],
                                        Path(tmp))
                rows.append((f"net, decoder kernels {kernels}, heads {head}, ONNX Runtime (batch 1)",
                             f"{per_call_ms(lambda: sess.run(None, {'grids': grid[None, None]})):.1f} ms"))
            sess = onnx_session_for(VGNNet().eval(), torch.from_numpy(grid[None, None]), "grids",
                                    ["quality", "rotation", "width"], Path(tmp))
            run = lambda gs: dict(zip(("quality", "rotation", "width"), sess.run(None, {"grids": np.stack(gs)[:, None]})))  # noqa: E731
            cfg = DecodeConfig()
        net_ms = per_call_ms(lambda: run([grid]))
        v = run([grid])
        dec_ms = per_call_ms(lambda: decode(grid, v["quality"][0, 0], v["rotation"][0], v["width"][0, 0], cfg))
        rows += [("net, VGN's kernels, ONNX Runtime (batch 1)" if not args.export else "net, ONNX Runtime (batch 1)", f"{net_ms:.1f} ms"), ("selection (smoothing, masks, NMS)", f"{dec_ms:.1f} ms")]
        if args.export:
            plan_ms = per_call_ms(lambda: pred.plan(depth, K, T))
            rows.append((f"plan in all ({Path(args.export).name}: {pred.meta.get('artifact')})", f"{plan_ms:.1f} ms"))
    if args.train:
        rows += training_rows()
    if args.label_scenes:
        from graspkit.tasks.sim.settings import protocol_config
        from perception.native import quiet_c_output
        from sim.labels6d import Labels6DConfig, label_scene, object_sets

        lc = Labels6DConfig()
        sim_cfg = protocol_config("vgn_checked")
        sets = object_sets()
        t = time.perf_counter()
        with quiet_c_output():
            records = [label_scene(sets, sim_cfg, lc, s) for s in range(args.label_scenes)]
        seconds = time.perf_counter() - t
        n = sum(len(r["grasps"]) for r in records)
        rows.append((f"physics labels, 1 process, {args.label_scenes} scenes ({n} grasps)", f"{n / seconds:.2f} grasps/s"))
    report(f"6-DoF grasps, torch threads {torch.get_num_threads()}", rows)


def training_rows(batch: int = 16, grasps: int = 48) -> list[tuple[str, str]]:
    """Training scenes / s (forward, VGN's losses, backward, AdamW step) on random grids and grasps."""
    import torch

    from models.vgn_net import VGNModule

    rows = []
    for kernels, head in (((3, 3, 5), 5), ((3, 3, 3), 3), ((3, 3, 3), 1)):
        torch.manual_seed(0)
        m = VGNModule(decoder_kernels=kernels, head_kernel=head)
        opt = torch.optim.AdamW(m.parameters(), 1e-3)
        n = batch * grasps
        b = (torch.rand(batch, 1, 40, 40, 40), torch.arange(batch).repeat_interleave(grasps), torch.randint(0, 40, (n, 3)),
             (torch.rand(n) > 0.5).float(), torch.nn.functional.normalize(torch.randn(n, 2, 4), dim=-1), torch.rand(n) * 8)

        def step():
            loss = m.losses(b)["loss"]
            opt.zero_grad()
            loss.backward()
            opt.step()

        ms = per_call_ms(step, n=3, warmup=1)
        rows.append((f"training, decoder kernels {kernels}, heads {head}, batch {batch} scenes", f"{1000 * batch / ms:.1f} scenes/s"))
    return rows


if __name__ == "__main__":
    main()
