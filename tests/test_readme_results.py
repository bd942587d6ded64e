"""The README's generated comparisons: the scene CNNs against BoVW (per-split pairs and the paired
difference's standard error), the purpose maps at both threshold rules."""

from scripts.readme_results import comparisons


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
    metrics = {f"eval/clutter_{k}": v for k, v in dict(scenes=40, meshes=13, overlap_p=0.9, overlap_r=0.8, overlap_f=0.847,
                                                         boundary_p=0.7, boundary_r=0.6, boundary_f=0.646, iou75=0.8,
                                                         spurious=0.25, seg_ms_median=210.0).items()}
    write_table(metrics, run / "clutter.md")
    readme = tmp_path / "README.md"
    readme.write_text("before\n<!-- results:scene_clutter:start -->\nold\n<!-- results:scene_clutter:end -->\nafter\n")
    single_run("scene_clutter", run, readme)
    text = readme.read_text()
    assert "old" not in text and text.startswith("before\n") and text.endswith("after\n")
    assert "`python train.py experiment=scene_clutter hydra.run.dir=logs/scene_clutter_v9`" in text
    assert "| overlap P / R / F | 0.900 / 0.800 / 0.847 | F ≥ 0.9 |" in text and "40 scenes of 13 held-out" in text
