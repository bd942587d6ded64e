"""The tool protocol (protocol=tools): real workshop tools with their real mass and inertia, the right
part judged by contact, task-oriented planners, and bad tool folders."""

import shutil

import numpy as np
import pytest

from graspkit.errors import GraspkitError
from tests.helpers import ROOT

TOOLS = ROOT / "data" / "workshop_tools"


@pytest.fixture(scope="module")
def tools_cfg():
    from graspkit.tasks.sim.settings import protocol_config

    return protocol_config("tools")


@pytest.fixture(scope="module")
def hammer():
    from sim.tools import load_tool
    from sim.worlds import CACHE

    return load_tool(TOOLS / "Hammer", CACHE)


def _settled(cfg, asset, seed=5):
    from sim.protocol import make_world

    world, hand = make_world(cfg)
    world.generate("tool", {asset.name: asset}, 1, seed)
    return world, hand, next(iter(world.bodies))


def test_a_tools_mass_and_inertia_after_loading_are_its_inertia_yamls(tools_cfg, hammer):
    import yaml

    from sim.world import quat_to_matrix

    spec = yaml.safe_load((TOOLS / "Hammer" / "Inertia.yaml").read_text())["OBJECT"]
    world, _, uid = _settled(tools_cfg, hammer)
    info = world.p.getDynamicsInfo(uid, -1)
    assert info[0] == pytest.approx(spec["MASS"])
    R_body = quat_to_matrix(world.p.getBasePositionAndOrientation(uid)[1])
    R_mesh = world.pose(uid)[:3, :3]
    inertia_mesh = R_mesh.T @ R_body @ np.diag(info[2]) @ R_body.T @ R_mesh  # the body's inertia in the mesh's axes
    assert np.allclose(inertia_mesh, np.asarray(spec["INERTIA_WRT_COM"]), atol=1e-8)
    com = world.pose(uid) @ np.r_[spec["COM_WRT_MESH"], 1.0]  # the centre of mass is the body's origin
    assert np.allclose(com[:3], world.p.getBasePositionAndOrientation(uid)[0], atol=1e-6)
    assert world.lowest_point(uid) < 0.005  # settled on the table
    world.close()


def _grasp_on(world, uid, kind, region):
    """A top-down grasp across the settled tool's points of `region`: across the middle of the use
    region; on the handover region, across its part nearest the use region (the shaft by the head)."""
    truth = kind.truth(world)
    pts = truth["points"][truth["regions"] == region]
    c = pts.mean(0)
    if region == 2:
        use = truth["points"][truth["regions"] == 1].mean(0)
        d = np.linalg.norm(pts - use, axis=1)
        pts = pts[(d >= np.quantile(d, 0.05)) & (d <= np.quantile(d, 0.25))]
        c = pts.mean(0)
    axis = np.linalg.svd(pts[:, :2] - c[:2], full_matrices=False)[2][0]
    x = np.array([-axis[1], axis[0], 0.0])
    T = np.eye(4)
    T[:3, 0], T[:3, 2] = x, [0, 0, -1.0]
    T[:3, 1] = np.cross(T[:3, 2], x)
    near = pts[np.linalg.norm(pts[:, :2] - c[:2], axis=1) < 0.02]
    T[:3, 3] = [c[0], c[1], max(near[:, 2].max() - 0.012, 0.029 + 0.004)]  # the fingertips (2.9 cm down) over the table
    return T


def test_a_grasp_on_the_hammers_handle_is_the_right_part_for_use_and_its_head_is_not(tools_cfg, hammer):
    from sim.worlds import world_kind

    kind = world_kind(tools_cfg)
    world, hand, uid = _settled(tools_cfg, hammer)
    state = world.save_state()
    handle = kind.judge(world, hand.execute(_grasp_on(world, uid, kind, 1)), "use")
    assert handle["right_part"] and handle["lifted"] and handle["success"] and handle["contact_regions"] == [1]
    world.restore_state(state)
    head = kind.judge(world, hand.execute(_grasp_on(world, uid, kind, 2)), "use")
    assert not head["right_part"] and not head["success"] and 2 in head["contact_regions"]
    world.close()


@pytest.mark.slow
def test_the_tool_job_runs_both_tasks_with_every_planner(tmp_path):
    import graspkit.sim

    (tmp_path / "tools").mkdir()
    shutil.copytree(TOOLS / "Hammer", tmp_path / "tools" / "Hammer")  # a user's own folder of tools
    for planner in ("tool_oracle", "task_agnostic", "tool_geometric"):
        m = graspkit.sim.run(planner, protocol="tools", scene="tool", poses=1, seed=0,
                             overrides=[f"tools.dir={tmp_path / 'tools'}"]).metrics
        assert set(m["tools"]) == {"Hammer"} and m["use"]["attempts"] == m["handover"]["attempts"] == 1
        assert all(0.0 <= m[t][k] <= 1.0 for t in ("use", "handover") for k in ("right_part", "lifted", "success"))
    assert m["object_set"] == "workshop tools" and m["poses"] == 1


def _copy_tool(tmp_path, name="Hammer"):
    folder = tmp_path / "bad" / name
    shutil.copytree(TOOLS / name, folder)
    return folder


def test_a_bad_tool_folder_is_one_line_naming_the_file(tmp_path):
    from sim.tools import load_tool, load_tools, read_ply_faces
    from scripts.vendor_tools import write_ply_faces

    folder = _copy_tool(tmp_path)
    (folder / "regions.txt").unlink()
    with pytest.raises(GraspkitError, match="lacks regions.txt") as err:
        load_tools(folder.parent, tmp_path / "cache")
    assert "\n" not in str(err.value)
    folder = _copy_tool(tmp_path / "m")
    v, t, c, comment = read_ply_faces(folder / "mesh.ply")
    write_ply_faces(folder / "mesh.ply", v * 1000.0, t, c, comment)  # a mesh written in micrometres: a 300 m hammer in mm
    with pytest.raises(GraspkitError, match=r"mesh.ply: 3.+ m long after mm -> m") as err:
        load_tool(folder, tmp_path / "cache")
    assert "must be in millimetres" in str(err.value) and "\n" not in str(err.value)
    with pytest.raises(GraspkitError, match="unknown tool"):
        load_tools(TOOLS, tmp_path / "cache", names=["Chisel"])


def test_an_unknown_task_is_one_line():
    from sim.tool_planners import TaskPlanner
    from sim.tools import check_task

    with pytest.raises(GraspkitError, match="unknown task 'cut' \\(tasks: use, handover\\)"):
        check_task("cut")
    with pytest.raises(GraspkitError, match="unknown task 'cut'"):
        TaskPlanner("oracle").plan(None, np.random.default_rng(0), task="cut")
    with pytest.raises(GraspkitError, match="unknown task labeller"):
        TaskPlanner("magic")


def test_task_planners_rank_by_the_grasp_scorer_unless_told_the_sampler():
    from graspkit.tasks.sim.planners import resolve_planner

    scored, plain = resolve_planner("tool_oracle"), resolve_planner("tool_oracle")
    plain.set_decode({"rank": "sampler"})
    assert scored.name.endswith("+ scorer") and scored.score_candidates is not None
    assert plain.score_candidates is None and plain.name == "oracle (true regions) (rank sampler)"
    assert scored.cfg.tsdf_resolution == 160 and plain.cfg.tsdf_resolution == 120  # the scorer's voxel (0.3 m / 80)
    with pytest.raises(GraspkitError, match="takes nothing after ':'"):
        resolve_planner("tool_oracle:magic")
    with pytest.raises(GraspkitError, match="decode.rank must be"):
        plain.set_decode({"rank": "best"})
    with pytest.raises(GraspkitError, match="planner 'tool_parts' is the export /nowhere/export, which does not exist yet"):
        resolve_planner("tool_parts", aliases={"tool_parts": "/nowhere/export"})
