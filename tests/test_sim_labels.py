"""Grasp labels from physics (sim/labels.py, `graspkit sim mode=labels`) and the grasp2d nets
trained on them (data=sim_grasps)."""

import json

import numpy as np
import pytest

from perception.errors import GraspkitError
from tests.helpers import ROOT, compose_train

# three train meshes (their convex decompositions are built once, a few seconds each on a fresh clone)
TINY = ["+labels.settings.scenes_per_shard=1", "+labels.settings.candidates=8", "+labels.settings.tilt_deg=30",
        "labels.only=[010_potted_meat_can,026_sponge,058_golf_ball]", "labels.jobs=1"]


def make_labels(folder, *overrides) -> float:
    """`graspkit sim mode=labels labels.folder=FOLDER ...` in this process (simulate.py's job)."""
    from hydra import compose, initialize_config_dir

    import graspkit.config  # noqa: F401  (resolvers)
    from graspkit.tasks.sim.app import job

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("simulate", overrides=["mode=labels", f"labels.folder={folder}", *overrides])
    return job(cfg)


@pytest.fixture(scope="module")
def labels(tmp_path_factory):
    """Two shards of one scene each, 8 executed grasps per scene, about half of them tilted."""
    folder = tmp_path_factory.mktemp("labels")
    make_labels(folder, "labels.shards=2", *TINY)
    return folder


@pytest.mark.slow
def test_generation_writes_shards_and_resumes_without_duplicates(labels, tmp_path):
    from perception.clutter import mesh_split
    from sim.labels import targets

    manifest = json.loads((labels / "manifest.json").read_text())
    assert sorted(manifest["shards"]) == ["shard_00000.npz", "shard_00001.npz"] and manifest["version"] == 1
    test_meshes = set(mesh_split([p.stem for p in (ROOT / "data" / "ycb_meshes").glob("*.ply")])["test"])
    assert manifest["meshes"] == ["010_potted_meat_can", "026_sponge", "058_golf_ball"]
    assert not set(manifest["meshes"]) & test_meshes  # train meshes only
    records = [json.loads(line) for line in (labels / "grasps.jsonl").read_text().splitlines()]
    assert len(records) == sum(s["grasps"] for s in manifest["shards"].values()) == 16
    assert all(r["cause"] and isinstance(r["success"], bool) and len(r["quaternion_xyzw"]) == 4 for r in records)
    tilts = np.array([r["tilt_deg"] for r in records])
    assert ((tilts > 1) & (tilts <= 30.01)).any() and (tilts == 0).any() and (tilts <= 30.01).all()
    with np.load(labels / "shard_00000.npz") as z:
        assert z["rgb"].shape == (1, 480, 640, 3) and z["maps"].shape == (1, 4, 480, 640)
        assert z["grasp_px"].shape == (8, 5) and len(z["grasp_success"]) == 8
        np.testing.assert_allclose(z["grasp_tilt_deg"], tilts[:8], atol=0.01)
        # the map targets come from the successful top-down grasps only
        top_down = [dict(r, success=r["success"] and r["tilt_deg"] == 0) for r in records[:8]]
        np.testing.assert_allclose(z["maps"][0], targets(top_down, (480, 640), 32.0).astype(np.float16))
    # an interrupted run (shard 0 only) finished by a second call: shard 1 is made, shard 0 not again
    partial = tmp_path / "partial"
    make_labels(partial, "labels.shards=1", *TINY)
    first = (partial / "shard_00000.npz").stat().st_mtime_ns
    make_labels(partial, "labels.shards=2", *TINY)
    again = json.loads((partial / "manifest.json").read_text())
    assert sorted(again["shards"]) == sorted(manifest["shards"]) and (partial / "shard_00000.npz").stat().st_mtime_ns == first
    assert len((partial / "grasps.jsonl").read_text().splitlines()) == 16
    # the same seeds give the same labels
    assert [s["successes"] for s in again["shards"].values()] == [s["successes"] for s in manifest["shards"].values()]
    with pytest.raises(GraspkitError, match="other settings"):
        make_labels(partial, "labels.shards=1", *[o.replace("candidates=8", "candidates=5") for o in TINY])
    with pytest.raises(GraspkitError, match="unknown label setting"):
        make_labels(tmp_path / "x", "+labels.settings.candidatez=5")
    with pytest.raises(GraspkitError, match="labels.only takes train meshes, not .*005_tomato_soup_can"):
        make_labels(tmp_path / "x", "labels.only=[005_tomato_soup_can]")


def test_targets_of_a_hand_built_grasp():
    """A successful grasp at (40, 30), closing along the image x axis, 24 px open, 8 px jaws:
    quality 1 on the middle third of its rectangle, cos 2θ = 1, sin 2θ = 0, width 24 / 32; a
    failed grasp and a tilted one (a 6-DoF record, not a top-down target) add nothing."""
    from sim.labels import targets

    ok = {"u": 40.0, "v": 30.0, "angle": 0.0, "width_px": 24.0, "jaw_px": 8.0, "success": True}
    bad = {**ok, "u": 10.0, "success": False}
    tilted = {**ok, "u": 65.0, "tilt_deg": 20.0}
    maps = targets([ok, bad, tilted], (60, 80), 32.0)
    on = maps[0] > 0
    ys, xs = np.nonzero(on)
    assert 36 <= xs.min() <= 37 and 43 <= xs.max() <= 44 and 26 <= ys.min() <= 27 and 33 <= ys.max() <= 34
    assert np.allclose(maps[1][on], 1) and np.allclose(maps[2][on], 0) and np.allclose(maps[3][on], 24 / 32)
    assert not on[:, :20].any()


@pytest.mark.slow
def test_grasp_nets_train_on_sim_labels_and_name_them(labels, tmp_path):
    """data=sim_grasps through train.py: the grasp2d protocol on the labelled scenes (RGB + depth)
    and an export whose model card names the label set and its meshes."""
    from graspkit.training import train

    cfg = compose_train(tmp_path, "task=grasp2d", "data=sim_grasps", f"data.root={labels}", "model=ggcnn2",
                        "trainer.max_epochs=1", "data.crop=64", "data.image_height=96", "task.protocol.n_splits=2",
                        "task.runner.overlays=1")
    train(cfg)
    meta = json.loads((tmp_path / "export" / "model.json").read_text())
    assert meta["in_channels"] == 4 and meta["data"]["name"] == "sim_grasps" and meta["data"]["sim_labels_version"] == 1
    assert meta["data"]["meshes"] == json.loads((labels / "manifest.json").read_text())["meshes"]
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert 0 <= metrics["eval/acc_top1_mean"] <= 1


def test_missing_labels_are_a_one_line_error(tmp_path):
    from datamodules.sim_grasps import SimGraspDataModule

    with pytest.raises(GraspkitError, match="graspkit sim mode=labels"):
        SimGraspDataModule(str(tmp_path)).setup()


@pytest.mark.slow
def test_label_jobs_compose_for_machines_and_run_a_shard_range(tmp_path):
    """experiment=sim_labels: shard ranges of one folder as joblib or SLURM jobs; one job's range
    through simulate.py's job function."""
    from hydra import compose, initialize_config_dir
    from omegaconf import open_dict

    import graspkit.config  # noqa: F401  (resolvers)
    from graspkit.tasks.sim.app import job

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("simulate", overrides=["experiment=sim_labels"], return_hydra_config=True)
        assert cfg.hydra.sweeper.params["labels.first"] == "0,10,20" and cfg.mode == "labels"
        slurm = compose("simulate", overrides=["experiment=sim_labels", "hydra/launcher=slurm"], return_hydra_config=True)
        assert "submitit" in slurm.hydra.launcher._target_
        cfg_job = compose("simulate", overrides=["mode=labels", f"labels.folder={tmp_path}", "labels.first=3",
                                                 "labels.shards=1", "labels.jobs=1", "+labels.settings.scenes_per_shard=1",
                                                 "+labels.settings.candidates=2", "labels.only=[026_sponge]"])
    with open_dict(cfg_job):
        cfg_job.paths.output_dir = str(tmp_path / "job")
    assert job(cfg_job) == 1.0
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert list(manifest["shards"]) == ["shard_00003.npz"] and manifest["labels"]["candidates"] == 2
