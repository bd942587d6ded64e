"""`graspkit sim-labels FOLDER`: grasp labels from physics (sim/labels.py) for the grasp2d nets
(`python train.py task=grasp2d data=sim_grasps data.root=FOLDER`). Train meshes only: the test
meshes stay for the benchmark. Resumable (run it again to finish an interrupted folder);
machines share a folder's work by shard ranges (`--first`, `--shards`)."""

from __future__ import annotations

import time
from pathlib import Path

from graspkit import REPO_ROOT
from graspkit.errors import GraspkitError, OneLineArgumentParser


def main(argv=None) -> None:
    from graspkit.tasks.sim.bench import CACHE, mesh_set, read_sim_config, top_down
    from sim.labels import LabelConfig, generate

    p = OneLineArgumentParser(prog="graspkit sim-labels", description=__doc__)
    p.add_argument("folder", help="where the shards and manifest.json go")
    p.add_argument("--shards", type=int, default=10, help="shards to make (each --set labels.scenes_per_shard scenes)")
    p.add_argument("--first", type=int, default=0, help="the first shard's index (machines take disjoint ranges)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--jobs", type=int, default=2, help="processes (joblib)")
    p.add_argument("--meshes-dir", default=str(REPO_ROOT / "data" / "ycb_meshes"))
    p.add_argument("--only", nargs="+", default=None, metavar="MESH", help="these train meshes only (default: all)")
    p.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                   help="a label setting (labels.candidates=16) or a sim setting (gripper.finger_force=30); repeatable")
    args = p.parse_args(argv)
    if args.shards < 1 or args.first < 0 or args.jobs < 1:
        raise GraspkitError("--shards and --jobs must be at least 1, --first at least 0")
    import yaml

    sim_over, label_over = {}, {}
    for item in args.set:
        key, sep, value = item.partition("=")
        section, dot, name = key.partition(".")
        if not sep or not dot:
            raise GraspkitError(f"--set takes SECTION.KEY=VALUE, not '{item}'")
        target = label_over if section == "labels" else sim_over.setdefault(section, {})
        target[name] = yaml.safe_load(value)
    cfg = read_sim_config(None, sim_over)
    lc = LabelConfig.from_dict(label_over)
    names = None
    if args.only:
        from perception.clutter import mesh_split

        train = mesh_split([p.stem for p in Path(args.meshes_dir).glob("*.ply")])["train"]
        bad = [n for n in args.only if n not in train]
        if bad:
            raise GraspkitError(f"--only takes train meshes; not train meshes: {', '.join(bad)}")
        names = list(args.only)
    assets, left_out = mesh_set(cfg, Path(args.meshes_dir), "train", names=names)
    started = time.perf_counter()
    manifest = generate(Path(args.folder), range(args.first, args.first + args.shards), Path(args.meshes_dir),
                        sorted(assets), cfg, lc, top_down(cfg), args.seed, args.jobs, CACHE)
    shards = manifest["shards"].values()
    grasps, ok = sum(s["grasps"] for s in shards), sum(s["successes"] for s in shards)
    print(f"{args.folder}: {len(manifest['shards'])} shards, {sum(s['scenes'] for s in shards)} scenes, {grasps} grasps, "
          f"{ok} successful ({100 * ok / max(grasps, 1):.1f} %); this call {time.perf_counter() - started:.0f} s")
