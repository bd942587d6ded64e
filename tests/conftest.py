"""Shared fixtures. Plain helpers (paths, the CLI runner, config composition) are in
tests/helpers.py; the project root is on sys.path through pytest's `pythonpath` setting."""

import os

import numpy as np
import pytest

from tests.helpers import DESCRIPTIONS, VOTES


def pytest_configure(config):
    """Under pytest-xdist every worker (and the CLIs it starts) computes on one thread: two
    workers on two cores, not two workers each spawning a thread per core."""
    if os.environ.get("PYTEST_XDIST_WORKER"):
        os.environ["OMP_NUM_THREADS"] = "1"
        os.environ["MKL_NUM_THREADS"] = "1"
        import torch

        torch.set_num_threads(1)


@pytest.fixture(scope="session")
def text_dataset():
    from datamodules.text_grasps import load_text_grasps

    return load_text_grasps(DESCRIPTIONS, VOTES)


@pytest.fixture(scope="session")
def texts_labels(text_dataset):
    texts = np.array([text_dataset.text(i) for i in range(len(text_dataset.objects))], dtype=object)
    return texts, text_dataset.labels


@pytest.fixture(scope="session")
def sim_boxes(tmp_path_factory):
    """(mesh folder, assets) of the two test boxes (tests.helpers.write_box_meshes), with their
    convex decompositions in the project's cache."""
    from graspkit.tasks.sim.settings import CACHE
    from sim.config import ObjectConfig
    from sim.objects import load_assets
    from tests.helpers import write_box_meshes

    folder = write_box_meshes(tmp_path_factory.mktemp("sim_meshes"))
    names = sorted(p.stem for p in folder.glob("*.ply"))
    return folder, load_assets(folder, names, ObjectConfig(), CACHE)


def pytest_report_header(config):
    """The machine's reference figure beside the suite's time: machines of one kind differ 2-3x."""
    if os.environ.get("PYTEST_XDIST_WORKER"):
        return None
    from graspkit.environment import reference_line

    return reference_line()


@pytest.fixture(scope="module")
def segmentation_cfg():
    """The scene task's segmentation section, as the composed config gives it."""
    import graspkit.config  # noqa: F401  (resolvers: the learned segmenter's cache paths)
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from tests.helpers import ROOT

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=["task=scene"])
    return OmegaConf.to_container(cfg.task.runner.segmentation, resolve=True)
