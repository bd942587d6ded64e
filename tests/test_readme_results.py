"""The README's generated comparisons: the scene CNNs against BoVW (per-split pairs and the paired
difference's standard error), the purpose maps at both threshold rules."""

import json

from scripts.readme_results import comparisons
from tests.helpers import ROOT


def job(model, data, accs):
    metrics = {"eval/acc_mean": sum(accs) / len(accs)} | {f"eval/acc_repeat{i}": a for i, a in enumerate(accs)}
    return {"model": model, "data": data, "overrides": [], "metrics": metrics}


def test_scene_comparison_pairs_splits_and_gives_the_standard_error():
    jobs = [job("bovw_svm", "caltech", [0.80, 0.90, 0.70]), job("crop_cnn", "caltech", [0.90, 0.90, 0.60])]
    (line,) = comparisons("scene", jobs)
    # differences +0.1, 0, -0.1: mean 0, sample std 0.1, standard error 0.1 / sqrt(3) = 0.058
    assert "per split CNN/BoVW 0.900/0.800, 0.900/0.900, 0.600/0.700" in line
    assert "paired difference +0.000 ± 0.058 (standard error over 3 splits; CNN ahead on 1, behind on 1)" in line
    assert "does not beat" in line
    jobs.append(job("crop_cnn_scratch", "caltech", [0.5, 0.6, 0.7]))
    assert [ln.split(":")[1].split("(")[0].strip() for ln in comparisons("scene", jobs)] == ["crop_cnn", "crop_cnn_scratch"]


def test_scene_comparison_without_repeats_has_no_paired_part():
    jobs = [job("bovw_svm", "trashnet", [0.6]), job("crop_cnn", "trashnet", [0.7])]
    (line,) = comparisons("scene", jobs)
    assert line == "- trashnet: crop_cnn (pretrained EfficientNet-Lite0) 0.700 vs bovw_svm 0.600: it beats BoVW (+0.100)."


def test_purpose_comparison_reports_both_threshold_rules_and_ap():
    def maps(model, fpfn):
        keys = {"fp_tuned": 4.0, "fn_tuned": 6.0, "fpfn_tuned": fpfn, "fp": 2.0, "fn": 30.0, "ap": 80.0, "threshold": 0.31}
        return {"model": model, "data": "umd_i", "overrides": [],
                "metrics": {f"eval/grasp_{k}_mean": v for k, v in keys.items()}}

    lines = comparisons("purpose", [maps("grasp_glm", 20.0), maps("heatmap_cnn", 5.0)])
    assert lines == ["- grasp_glm: FP/FN 4.00/6.00% at the threshold balanced on training images (mean 0.31), "
                     "2.00/30.00% at 0.5; AP 80.0%.",
                     "- heatmap_cnn: FP/FN 4.00/6.00% at the threshold balanced on training images (mean 0.31), "
                     "2.00/30.00% at 0.5; AP 80.0%."]


def test_single_run_table_goes_between_its_markers(tmp_path):
    from graspkit.tasks.scene.clutter import write_table
    from scripts.readme_results import single_run

    run = tmp_path / "scene_clutter_v9"
    run.mkdir()
    from graspkit.tasks.scene.clutter import key

    metrics = {key("depth", "calibrated", k): v for k, v in dict(scenes=40, overlap_p=0.9, overlap_r=0.8, overlap_f=0.847,
                                                                 iou75=0.8, spurious=0.25, robot_kept=0, off_table_kept=1,
                                                                 splits=3, merges=2, missed_flat=4, ms_median=210.0).items()}
    metrics.update({"eval/clutter_segmenters": ["depth"], "eval/clutter_meshes": 13})
    write_table(metrics, run / "clutter.md")
    readme = tmp_path / "README.md"
    readme.write_text("before\n<!-- results:scene_clutter:start -->\nold\n<!-- results:scene_clutter:end -->\nafter\n")
    single_run("scene_clutter", run, readme)
    text = readme.read_text()
    assert "old" not in text and text.startswith("before\n") and text.endswith("after\n")
    assert "`python train.py experiment=scene_clutter hydra.run.dir=logs/scene_clutter_v9`" in text
    assert "| rules (depth) | calibrated renders | 0.847 | 0.800 | 0.25 | 0 / 1 | 3 / 2 / 4 | 210 |" in text
    assert "40 calibrated renders of 13 held-out" in text


def _sweep_job(model, sweep, seen, unseen, paper=None, seconds=120.0):
    return {"model": model, "data": "ycb_rendered", "paper": paper or {},
            "overrides": [f"data.capture.sweep_deg={sweep}", f"model={model}", "experiment=paper_shape3d"],
            "metrics": {"eval/acc_seen_mean": seen, "eval/acc_seen_std": 0.01, "eval/acc_unseen_mean": unseen,
                        "time/cv_seconds": seconds}}


def test_readme_table_one_row_per_model_paper_beside_ours():
    """Headers in words, the paper's figure right after ours (once when it is the same for every
    variant), the sweep as columns, no overrides column when only the sweep differs, minutes."""
    from graspkit.report import Column, readme_table

    paper = {"eval/acc_seen_mean": 0.891}
    jobs = [_sweep_job("eigenshape_euclid", 90, 0.775, 0.529, paper), _sweep_job("pointnet", 90, 0.908, 0.783),
            _sweep_job("eigenshape_euclid", 180, 0.650, 0.484, paper), _sweep_job("pointnet", 180, 0.883, 0.741, seconds=60)]
    cols = [Column("eval/acc_seen", "accuracy, seen objects"), Column("eval/acc_unseen", "accuracy, unseen objects")]
    lines = readme_table(jobs, cols, "data.capture.sweep_deg", "{}°").splitlines()
    assert lines[0] == ("| model | accuracy, seen objects (90°) | accuracy, seen objects (180°) | paper | "
                        "accuracy, unseen objects (90°) | accuracy, unseen objects (180°) | time (min) |")
    assert lines[2] == "| eigenshape_euclid | 0.775 ± 0.010 | 0.650 ± 0.010 | 0.891 | 0.529 | 0.484 | 4.0 |"
    assert lines[3] == "| pointnet | 0.908 ± 0.010 | 0.883 ± 0.010 | — | 0.783 | 0.741 | 3.0 |"
    assert len(lines) == 4


def test_readme_table_shows_the_overrides_that_differ():
    from graspkit.report import Column, readme_table

    jobs = [{"model": "bovw_svm", "data": d, "overrides": [f"data={d}", "model=bovw_svm"], "paper": {"eval/acc_mean": 0.87},
             "metrics": {"eval/acc_mean": a, "time/cv_seconds": 30.0}} for d, a in (("caltech", 0.9), ("trashnet", 0.6))]
    lines = readme_table(jobs, [Column("eval/acc", "accuracy %", 100, 1)]).splitlines()
    assert lines[0] == "| model | data | accuracy % | paper | time (min) |"
    assert lines[2:] == ["| bovw_svm | caltech | 90.0 | 87.0 | 0.5 |", "| bovw_svm | trashnet | 60.0 | 87.0 | 0.5 |"]


def test_environment_caption_names_the_lock(tmp_path):
    from graspkit.environment import describe, environment
    from scripts.readme_results import record_environment

    env = environment()
    assert env["lock"] and len(env["lock"]) == 12 and env["versions"]["torch"]
    assert describe(None) == "before the lock (versions not recorded)"
    on = describe({**env, "on_lock": True})
    assert on.startswith(f"requirements.lock {env['lock']} (torch ") and "numpy" in on
    assert describe({**env, "on_lock": False}).startswith("packages off the lock (")
    doc = tmp_path / "environment.md"
    doc.write_text("# x\n<!-- tables:start -->\n| table | command | lock | environment |\n|---|---|---|---|\n"
                   "| text | `old` | — | before the lock (versions not recorded) |\n<!-- tables:end -->\nafter\n")
    record_environment("text", "python train.py -m experiment=paper_text", [{"environment": {**env, "on_lock": True}}], doc)
    text = doc.read_text()
    assert "`old`" not in text and f"| text | `python train.py -m experiment=paper_text` | {env['lock']} |" in text
    assert text.endswith("<!-- tables:end -->\nafter\n")


def test_sim_table_mean_and_std_over_seeds_beside_gigas_figures(tmp_path):
    """The physics benchmark's table from job metrics: GSR / DR mean ± std over seeds per planner
    and scene type, single-object success, GIGA's published rows marked as theirs; then the README."""
    from graspkit.tasks.sim.tables import write_summary
    from scripts.readme_results import single_run

    def job(planner, scene, seed, gsr, dr, causes=None):
        metrics = {"planner": planner, "scene": scene, "seed": seed, "gsr": gsr, "dr": dr, "attempts": 10,
                   "successes": int(10 * gsr), "objects": 10, "rounds": 2, "causes": causes or {}, "seconds": 60.0}
        folder = tmp_path / "sim_grasp_v1" / f"{planner}_{scene}_{seed}"
        folder.mkdir(parents=True)
        (folder / "metrics.json").write_text(json.dumps(metrics))

    job("scene (bovw_svm)", "packed", 0, 0.6, 0.5)
    job("scene (bovw_svm)", "packed", 1, 0.8, 0.7, {"approach collision": 2})
    job("scene (bovw_svm)", "single", 0, 0.9, 0.9)
    job("random", "pile", 0, 0.1, 0.05, {"slipped during the lift": 9})
    table = write_summary(tmp_path / "sim_grasp_v1").read_text()
    assert "| scene (bovw_svm) | 70.0 ± 10.0 | 60.0 ± 10.0 |  |  | 90.0 | 30 |" in table
    assert "| random |  |  | 10.0 | 5.0 |  | 10 |" in table
    assert "| GIGA (HR) † | 87.9 | 86.0 | 69.8 | 51.1 | | |" in table and "† published: GIGA's Table I" in table
    assert "| random | 0 | 9 |" in table  # failures by cause: approach collision, slipped during the lift
    readme = tmp_path / "README.md"
    readme.write_text("<!-- results:sim_grasp:start -->\n<!-- results:sim_grasp:end -->\n")
    single_run("sim_grasp", tmp_path / "sim_grasp_v1", readme)
    assert "`python simulate.py -m experiment=sim_grasp hydra.sweep.dir=logs/sim_grasp_v1`" in readme.read_text()


def test_int8_table_costs_in_points_and_picks_the_default(tmp_path):
    """Accuracies lose points when int8 is lower; error rates (purpose FP+FN, in %) when higher."""
    from scripts.readme_results import int8_table

    def run(name, task, model, metric, fp32, int8):
        folder = tmp_path / name
        (folder / ".hydra").mkdir(parents=True)
        (folder / ".hydra" / "config.yaml").write_text(f"task: {{name: {task}, optimized_metric: {metric}}}\nmodel: {{name: {model}}}\n")
        (folder / ".hydra" / "overrides.yaml").write_text(f"- task={task}\n- evaluate_variants=[int8]\n- hydra.run.dir=x\n")
        (folder / "metrics.json").write_text(json.dumps({metric: fp32, f"int8/{metric}": int8}))
        return str(folder)

    doc = tmp_path / "q.md"
    doc.write_text("# q\n<!-- results:int8:start -->\n<!-- results:int8:end -->\n")
    int8_table([run("a", "shape3d", "pointnet", "eval/acc_unseen_mean", 0.80, 0.797),
                run("b", "purpose", "heatmap_cnn", "eval/grasp_fpfn_mean", 10.0, 11.0)], doc)
    rows = [r for r in doc.read_text().splitlines() if r.startswith("| shape3d") or r.startswith("| purpose")]
    assert "| +0.30 | int8 | — | `python train.py task=shape3d evaluate_variants=[int8]` |" in rows[0]
    assert "| +1.00 | fp32 |" in rows[1]


def test_headline_puts_ours_beside_the_paper_and_names_the_best_model(tmp_path):
    """The README's generated line per task, from a committed table record."""
    import json

    from scripts.readme_results import headline, write_headline

    jobs = json.loads((ROOT / "docs" / "results" / "shape3d.json").read_text())["jobs"]
    import re

    line = headline("shape3d", jobs)
    assert re.match(r"accuracy, seen objects: eigenshape_euclid 0\.\d{3} \(paper 0\.891\); eigenshape_mlp", line), line
    assert re.search(r"best here pointnet 0\.\d{3}\.$", line), line  # no paper figure for PointNet: ours alone
    readme = tmp_path / "README.md"
    readme.write_text("a\n<!-- headline:shape3d:start -->old<!-- headline:shape3d:end -->\nb\n")
    write_headline("shape3d", line, readme)
    assert readme.read_text() == f"a\n<!-- headline:shape3d:start -->{line}<!-- headline:shape3d:end -->\nb\n"


def test_the_readme_is_a_guide_not_a_report():
    """At most 1,500 words of prose and commands (the tables live in docs/results.md), and every
    headline it carries is generated (between markers that scripts/readme_results.py writes)."""
    import re

    text = (ROOT / "README.md").read_text()
    assert len(re.sub(r"<!--.*?-->", "", text).split()) <= 1500
    assert "<!-- results:" not in text and "/work/" not in text and "/home/" not in text
    for name in ("text", "purpose", "scene", "shape3d", "grasp2d", "sim_vgn"):
        assert f"<!-- headline:{name}:start -->" in text and f"<!-- headline:{name}:end -->" in text


def test_a_physics_sweep_joins_an_earlier_record_its_jobs_replacing_the_same_cells(tmp_path):
    from scripts.readme_results import join_sweeps

    def job(planner, seed, gsr):
        return {"planner": planner, "protocol": "vgn", "view": "side", "scene": "packed", "seed": seed, "gsr": gsr,
                "dr": gsr, "attempts": 10, "successes": int(10 * gsr), "objects": 10, "rounds": 2, "causes": {}, "seconds": 6.0}

    new = tmp_path / "sim_vgn_net"
    for seed, gsr in ((0, 0.5), (1, 0.6)):
        (new / f"{seed}").mkdir(parents=True)
        (new / f"{seed}" / "metrics.json").write_text(json.dumps(job("net", seed, gsr)))
    record = tmp_path / "sim_vgn.json"
    record.write_text(json.dumps([job("antipodal", 0, 0.8), job("net", 0, 0.1)]))
    assert join_sweeps(new, [str(record)]) == record.as_posix()
    jobs = json.loads((new / "summary.json").read_text())
    assert sorted((j["planner"], j["seed"], j["gsr"]) for j in jobs) == [("antipodal", 0, 0.8), ("net", 0, 0.5), ("net", 1, 0.6)]
    assert "| net | vgn / edge | 55.0 ± 5.0 |" in (new / "sim_readme.md").read_text()


def test_the_results_page_has_one_section_per_task():
    import re

    from graspkit import registry

    text = (ROOT / "docs" / "results.md").read_text()
    sections = re.findall(r"^## Task (\d+): (.+)$", text, re.M)
    numbers = [int(n) for n, _ in sections]
    assert numbers == list(range(1, len(registry.tasks()) + 1)), sections
    assert "<!-- results:grasp6d:start -->" in text and "| grasp_scorer |" in text
    readme = (ROOT / "README.md").read_text()
    assert all(f"| `{name}` |" in readme for name in registry.tasks())  # the README's top table names every task
