"""Write the grasp6d task's example input: one depth view (depth, K, T_world_camera) of a packed
scene of VGN's train objects, as GIGA's protocol sees it (the side view, dex noise).

    python scripts/grasp6d_example.py data/grasp6d/examples/packed_train_0.npz --seed 0
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def main(argv=None) -> Path:
    from graspkit.tasks.sim.settings import protocol_config
    from perception.native import quiet_c_output
    from sim.labels6d import object_sets, render_view
    from sim.vgn import DATA, VGNWorld

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("out")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--kind", default="packed", choices=("packed", "pile"))
    p.add_argument("--objects", type=int, default=4)
    args = p.parse_args(argv)
    cfg = protocol_config("vgn_checked")
    world = VGNWorld(cfg, DATA / "setup")
    try:
        with quiet_c_output():
            world.generate(args.kind, object_sets()[args.kind], args.objects, args.seed)
        obs = render_view(world.posed_meshes(), cfg, "side", [args.seed, 23])
    finally:
        world.close()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out, depth=obs.depth.astype(np.float32), K=obs.K, T_world_camera=obs.T_world_camera)
    print(f"{out}: {int(np.isfinite(obs.depth).sum())} readings")
    return out


if __name__ == "__main__":
    main()
