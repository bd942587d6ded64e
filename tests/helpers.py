"""Plain helpers the tests import (`from tests.helpers import ...`); fixtures live in conftest.py."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "data" / "text_grasps"
DESCRIPTIONS = DATA / "objectDescriptionsDataset"
VOTES = DATA / "objectLabelingDataset.csv"

def run_cli(*args, cwd=ROOT, timeout=900):
    """Run a CLI of the project the way a user does; returns the CompletedProcess."""
    env = {k: v for k, v in os.environ.items() if k != "GRASPKIT_DEBUG"}
    return subprocess.run([sys.executable, *map(str, args)], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=env)


def assert_one_line_error(proc):
    assert proc.returncode == 2, (proc.returncode, proc.stdout[-2000:], proc.stderr[-2000:])
    lines = [l for l in proc.stderr.splitlines() if l.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), proc.stderr
    assert "Traceback" not in proc.stderr


def compose_train(tmp_path, *overrides):
    """The real conf/train.yaml composed with overrides, writing into tmp_path (as a run would)."""
    from hydra import compose, initialize_config_dir
    from omegaconf import open_dict

    import graspkit.config  # noqa: F401  (resolvers)

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=list(overrides))
    with open_dict(cfg):
        cfg.paths.output_dir = str(tmp_path)
    return cfg



def run_in_process(main, *args) -> subprocess.CompletedProcess:
    """A CLI's `main(argv)` run in this process through graspkit's run_cli, as the command runs it:
    its exit code and what it printed, as run_cli's CompletedProcess. Each CLI also runs as a real
    process in at least one test; its other cases come here (a process costs 3-10 s of imports on a
    2-core machine)."""
    import contextlib
    import io

    from graspkit.errors import run_cli as cli

    argv = [str(a) for a in args]
    err, out, code = io.StringIO(), io.StringIO(), 0
    debug = os.environ.pop("GRASPKIT_DEBUG", None)
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            cli(lambda: main(argv))
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    finally:
        if debug is not None:
            os.environ["GRASPKIT_DEBUG"] = debug
    return subprocess.CompletedProcess(argv, code, out.getvalue(), err.getvalue())


def one_line_error_in_process(main, *args) -> str:
    """run_in_process, which must end in one `error: ...` line on stderr and exit code 2, printing
    nothing else; returns the line."""
    proc = run_in_process(main, *args)
    assert_one_line_error(proc)
    return proc.stderr.strip()


def write_box_meshes(folder) -> Path:
    """Two boxes as physics-benchmark meshes (metres, standing on z = 0, centred in x, y):
    001_tall_box 5 x 5 x 10 cm and 002_flat_box 4 x 8 x 4 cm."""
    import open3d as o3d

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for name, (x, y, z) in (("001_tall_box", (0.05, 0.05, 0.10)), ("002_flat_box", (0.04, 0.08, 0.04))):
        box = o3d.geometry.TriangleMesh.create_box(x, y, z)
        box.translate((-x / 2, -y / 2, 0))
        o3d.io.write_triangle_mesh(str(folder / f"{name}.ply"), box)
    return folder


def top_down_grasp(x, y, z, yaw=0.0):
    """A world-frame grasp pose: approach straight down, closing along (cos yaw, sin yaw, 0)."""
    import numpy as np

    T = np.eye(4)
    T[:3, 0] = [np.cos(yaw), np.sin(yaw), 0]
    T[:3, 2] = [0, 0, -1]
    T[:3, 1] = np.cross(T[:3, 2], T[:3, 0])
    T[:3, 3] = [x, y, z]
    return T


def sim_box_sensor(assets, placed=(("001_tall_box", 0.05, 0.0), ("002_flat_box", -0.06, 0.03)), seed=0):
    """What a planner sees of the test boxes at rest on the simulated table (overhead camera),
    and the boxes' world positions by name. Each box in one colour: the tests of planners' geometry
    get no texture edges inside an object (the benchmark paints them in patches)."""
    import numpy as np

    from sim.camera import camera_pose, render
    from sim.config import SimConfig
    from sim.protocol import SensorInput
    from sim.world import World

    cfg = SimConfig()
    world = World(cfg)
    try:
        bodies = [world.add_object(assets[name], np.eye(3), [x, y, 0.001]) for name, x, y in placed]
        world.settle()
        obs = render(world.posed_meshes(), cfg.camera, camera_pose(cfg.camera, "overhead"), np.random.default_rng(seed),
                     patches=False)
        where = {b.name: world.pose(b.uid)[:3, 3] for b in bodies}
    finally:
        world.close()
    return SensorInput(obs.rgb, obs.depth, obs.K, obs.T_world_camera), where
