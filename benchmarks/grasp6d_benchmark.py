"""6-DoF task speed: one plan per observation (the TSDF, the net in ONNX Runtime fp32 and INT8,
VGN's selection) on the example view, and the physics labels' throughput (executed grasps per
second of one process).

    OMP_NUM_THREADS=2 python benchmarks/grasp6d_benchmark.py [--export EXPORT] [--label-scenes 4]
    OMP_NUM_THREADS=2 python benchmarks/grasp6d_benchmark.py --scorer data/grasp6d/scorer_export --label-scenes 0

--scorer: the learned grasp scorer's plan by stage (view volume, 2,000 candidates drawn, the sweep
check, the inputs, the net) beside the antipodal sampler's loop, and the plan's p50 / p95 over 20
candidate draws.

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
    p.add_argument("--scorer", help="a grasp scorer export: its plan's stages instead of the volumetric net's")
    args = p.parse_args(argv)
    depth, K, T = read_view(args.view)
    if args.scorer:
        rows = scorer_rows(args.scorer, depth, K, T)
        if args.label_scenes:
            rows += label_rows(args.label_scenes, {"sampler": "cone", "kinds": ["pile", "packed", "single", "single_true"],
                                                   "best_share": 0.3, "near_share": 0.2, "depth_jitter": [-0.03, 0.02]})
        report(f"6-DoF grasp scorer, torch threads {torch.get_num_threads()}", rows)
        return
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
        rows += label_rows(args.label_scenes)
    report(f"6-DoF grasps, torch threads {torch.get_num_threads()}", rows)


def label_rows(scenes: int, settings: dict | None = None) -> list[tuple[str, str]]:
    from graspkit.tasks.sim.settings import protocol_config
    from perception.native import quiet_c_output
    from sim.labels6d import Labels6DConfig, label_scene, object_sets

    lc = Labels6DConfig.from_dict(settings)
    sim_cfg = protocol_config("vgn_checked")
    sets = object_sets()
    t = time.perf_counter()
    with quiet_c_output():
        records = [label_scene(sets, sim_cfg, lc, s) for s in range(scenes)]
    seconds = time.perf_counter() - t
    n = sum(len(r["grasps"]) for r in records)
    return [(f"physics labels ({lc.sampler} sampler), 1 process, {scenes} scenes ({n} grasps)", f"{n / seconds:.2f} grasps/s")]


def scorer_rows(export: str, depth, K, T) -> list[tuple[str, str]]:
    """The scorer's plan by stage on one view, the antipodal sampler's loop beside it."""
    from graspkit.tasks.grasp6d.predictor import ScorerPredictor
    from perception.grasp_candidates import ViewVolume, plan_inputs, sample, sweep_states
    from sim.antipodal import AntipodalPlanner, Observation3D
    from sim.protocol import SensorInput

    pred = ScorerPredictor(export)
    cfg = pred.candidate_cfg
    vol = ViewVolume([(depth, K, T)], cfg)
    rng = np.random.default_rng(0)
    cand = sample(vol, rng, 2000)
    free = np.flatnonzero(~sweep_states(vol, cand.T).collides)
    top = cand.take(free[np.argsort(-cand.score[free])][: pred.plan_cfg.scored])
    x, _ = plan_inputs(vol, top)
    anti = AntipodalPlanner()
    obs = Observation3D(SensorInput(None, depth, K, T), anti.cfg)
    rows = [("view volume (cloud, normals, 80^3 voxel states)", f"{per_call_ms(lambda: ViewVolume([(depth, K, T)], cfg)):.1f} ms"),
            ("antipodal sampler's candidate loop (192 points x 6 yaws x 3 depths)",
             f"{per_call_ms(lambda: anti.candidates(obs, np.random.default_rng(0)), n=5):.1f} ms"),
            (f"2,000 candidates drawn and checked for points between the fingers ({len(cand)} kept)",
             f"{per_call_ms(lambda: sample(vol, np.random.default_rng(0), 2000)):.1f} ms"),
            (f"sweep check of the {len(cand)} kept (observed occupied, unknown, under the table; {len(free)} clear)",
             f"{per_call_ms(lambda: sweep_states(vol, cand.T)):.1f} ms"),
            (f"scorer inputs of the best {len(top)}", f"{per_call_ms(lambda: plan_inputs(vol, top)):.1f} ms"),
            (f"scorer net, ONNX Runtime ({pred.meta.get('artifact')}), {len(x)} candidates", f"{per_call_ms(lambda: pred.score(x)):.1f} ms")]
    times = []
    for k in range(20):
        t = time.perf_counter()
        pred.plan(depth, K, T, rng=np.random.default_rng(k))
        times.append(1000 * (time.perf_counter() - t))
    rows.append(("plan in all, p50 / p95 over 20 draws", f"{np.percentile(times, 50):.1f} / {np.percentile(times, 95):.1f} ms"))
    return rows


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
    from graspkit.errors import run_cli

    run_cli(main)  # a missing export or view: one line and exit 2
