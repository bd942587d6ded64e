"""The README's generated scene comparison: per-split pairs and the paired difference's standard error."""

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


def test_scene_comparison_without_repeats_has_no_paired_part():
    jobs = [job("bovw_svm", "trashnet", [0.6]), job("crop_cnn", "trashnet", [0.7])]
    (line,) = comparisons("scene", jobs)
    assert line == "- trashnet: crop_cnn 0.700 vs bovw_svm 0.600: the CNN beats BoVW (+0.100)."
