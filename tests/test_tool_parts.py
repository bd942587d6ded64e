"""The tool part model (task=tool_parts): labelled views of settled tools, folds by tool whose nets are
exported beside the final one, each tool planned in physics by the net that never saw it, bad inputs.
The model's forward, backward, export and parity run in tests/test_contract.py."""

import shutil

import numpy as np
import pytest
import yaml

from graspkit.errors import GraspkitError
from tests.helpers import ROOT

TOOLS = ROOT / "data" / "workshop_tools"
SMOKE = yaml.safe_load((ROOT / "conf" / "model" / "tool_parts.yaml").read_text())["smoke"]


@pytest.fixture(scope="module")
def parts_run(tmp_path_factory):
    """experiment=tool_parts on the model config's smoke tools, one epoch: (datamodule, export folder)."""
    from hydra.utils import instantiate

    from graspkit.model_factory import build_model
    from graspkit.training import fit_and_export, instantiate_datamodule
    from tests.helpers import compose_train

    tmp = tmp_path_factory.mktemp("parts")
    cfg = compose_train(tmp / "run", "experiment=tool_parts", *SMOKE, "trainer.max_epochs=1", "logger=none",
                        "export.quantize=fp32")
    dm = instantiate_datamodule(cfg)
    dm.setup()
    runner = instantiate(cfg.task.runner)
    model = build_model(cfg, dm)
    metrics = runner.evaluate(runner.cross_validate(model, dm, instantiate(cfg.task.protocol)), dm, tmp / "run", "tool_parts")
    return dm, metrics, fit_and_export(runner, model, dm, tmp / "export", cfg).folder


def _hammer_views():
    from sim.tool_views import protocol_sim_config, tool_views
    from sim.tools import load_tool
    from sim.worlds import CACHE

    return tool_views(load_tool(TOOLS / "Hammer", CACHE), protocol_sim_config("tools"), 900000)


def test_views_label_each_observed_point_by_the_nearest_labelled_point():
    from sim.tool_views import protocol_sim_config

    [side, top] = _hammer_views()
    assert (side["view"], top["view"]) == ("side", "overhead")
    for v in (side, top):
        assert len(v["points"]) == len(v["normals"]) == len(v["labels"]) == len(v["colours"]) > 500
        assert 0.0 <= v["colours"].min() and v["colours"].max() <= 1.0 and np.ptp(v["colours"], 0).max() > 0.1
        assert (v["points"][:, 2] > 0.004).all()  # above the table cut, as the planners see it
        assert set(np.unique(v["labels"])) == {0, 1, 2}  # a settled hammer shows its handle, shaft and head
    with pytest.raises(GraspkitError, match="unknown protocol 'toolz'"):
        protocol_sim_config("toolz")


@pytest.mark.slow
def test_every_fold_holds_out_its_tools_and_the_export_keeps_each_fold_net(parts_run):
    from graspkit.tasks.grasp6d.predictor import PartsPredictor

    dm, metrics, folder = parts_run
    assert metrics["eval/folds"] == 2 and 0.0 <= metrics["eval/miou"] <= 1.0
    assert {k.split("/")[1] for k in metrics if k.startswith("tool/")} == set(dm.groups.tolist())
    pred = PartsPredictor(folder)
    held = [h for _, h in pred.folds]
    assert sorted(t for h in held for t in h) == sorted(set(dm.groups.tolist()))  # every tool held out once
    assert not set.intersection(*held)
    for tool in dm.groups[:1].tolist() + ["Hacksaw"]:
        net, which = pred.for_tool(tool)
        if tool in pred.trained_on:
            assert which.startswith("fold") and tool in net.meta["held_out"]
        else:  # a tool the export never trained on: its own final net
            assert which == "export" and net is pred
    view = _hammer_views()[0]
    probs = pred.regions(view["points"], view["normals"], view["colours"])
    assert probs.shape == (len(view["points"]), 3) and np.allclose(probs.sum(1), 1.0, atol=1e-5)


@pytest.mark.slow
def test_the_parts_export_plans_a_tool_in_physics_by_the_fold_net_that_never_saw_it(parts_run, tmp_path):
    import graspkit.sim

    _, _, folder = parts_run
    (tmp_path / "tools").mkdir()
    shutil.copytree(TOOLS / "Hammer", tmp_path / "tools" / "Hammer")
    result = graspkit.sim.run(str(folder), protocol="tools", scene="tool", poses=1, seed=0,
                              overrides=[f"tools.dir={tmp_path / 'tools'}"])
    assert result.metrics["use"]["attempts"] == result.metrics["handover"]["attempts"] == 1
    planned = [r for r in result.records if r.get("labeller_model")]
    assert planned and all(r["labeller_model"].startswith("fold ") for r in planned)  # Hammer is a smoke tool


def test_bad_part_inputs_are_one_line(tmp_path):
    from datamodules.tool_parts import ToolPartsDataModule
    from graspkit.tasks.grasp6d.predictor import PartsPredictor
    from perception.tool_parts import part_features

    with pytest.raises(GraspkitError, match="unknown tool\\(s\\) Chisel"):
        ToolPartsDataModule(TOOLS, tools=["Chisel"]).setup()
    with pytest.raises(GraspkitError, match="tools folder not found"):
        ToolPartsDataModule(tmp_path / "none").setup()
    with pytest.raises(GraspkitError, match="NaN"):
        part_features(np.full((4, 3), np.nan), np.zeros((4, 3)))
    with pytest.raises(GraspkitError, match="\\(N, 3\\)"):
        part_features(np.zeros((4, 2)), np.zeros((4, 2)))
    with pytest.raises(GraspkitError, match="one RGB per point"):
        part_features(np.zeros((4, 3)), np.zeros((4, 3)), np.zeros((3, 3)))
    with pytest.raises(GraspkitError, match="not a tool part model export"):
        PartsPredictor(ROOT / "data" / "grasp6d" / "scorer_export")


@pytest.mark.slow
def test_the_purpose_planner_labels_the_tool_from_the_umd_grasp_map_of_its_crop(tmp_path):
    """A purpose export (the U-Net, one epoch on four UMD categories) as planner=EXPORT: each observed
    tool point is use or handover by the grasp map at its pixel; one round per task in physics."""
    from hydra.utils import instantiate

    import graspkit.sim
    from graspkit import registry
    from graspkit.model_factory import build_model
    from graspkit.tasks.purpose.predictor import PurposePredictor
    from graspkit.tasks.sim.planners import resolve_planner
    from graspkit.training import fit_and_export, instantiate_datamodule
    from tests.helpers import compose_train

    cfg = compose_train(tmp_path / "run", "task=purpose", "model=heatmap_cnn", *registry.get("purpose").smoke,
                        "model.input_size=64", "trainer.max_epochs=1", "logger=none", "export.quantize=fp32")
    dm = instantiate_datamodule(cfg)
    dm.setup()
    folder = fit_and_export(instantiate(cfg.task.runner), build_model(cfg, dm), dm, tmp_path / "export", cfg).folder
    planner = resolve_planner(str(folder))
    assert planner.name.startswith("purpose")
    (tmp_path / "tools").mkdir()
    shutil.copytree(TOOLS / "Hammer", tmp_path / "tools" / "Hammer")
    result = graspkit.sim.run(planner, protocol="tools", scene="tool", poses=1, seed=0,
                              overrides=[f"tools.dir={tmp_path / 'tools'}"])
    assert result.metrics["use"]["attempts"] == result.metrics["handover"]["attempts"] == 1
    assert all(r["labeller_model"] == "export" for r in result.records if r.get("executed"))
    grasp = PurposePredictor(folder).affordance_map(np.zeros((48, 64, 3), np.uint8))
    assert grasp.shape == (48, 64) and 0.0 <= grasp.min() <= grasp.max() <= 1.0
    with pytest.raises(GraspkitError, match="unknown affordance 'hold'"):
        PurposePredictor(folder).affordance_map(np.zeros((8, 8, 3), np.uint8), "hold")
