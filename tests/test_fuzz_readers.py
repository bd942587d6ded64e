"""Property-based fuzzing (hypothesis) of the dataset readers and predict inputs: whatever the
bytes, a reader returns valid data or raises GraspkitError (the one-line error the CLIs print),
never another exception."""

import functools
import io
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from tests.helpers import DESCRIPTIONS, VOTES
from graspkit.errors import GraspkitError

# derandomize: CI must fail or pass the same way on every run (a random seed once failed one run in
# many); run with `--hypothesis-seed=N` and derandomize off to explore new examples by hand.
FUZZ = settings(max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])


def _write(suffix: str, data: bytes) -> Path:
    folder = Path(tempfile.mkdtemp())
    path = folder / f"input{suffix}"
    path.write_bytes(data)
    return path


def _png_bytes(array: np.ndarray) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(array).save(buf, format="PNG")
    return buf.getvalue()


@FUZZ
@given(st.binary(max_size=4096), st.sampled_from([".png", ".jpg", ".bmp"]))
def test_read_rgb_random_bytes(data, suffix):
    from perception.image_io import read_rgb

    path = _write(suffix, data)
    try:
        image = read_rgb(path)
        assert image.ndim == 3 and image.shape[2] == 3 and image.dtype == np.uint8
    except GraspkitError:
        pass
    finally:
        shutil.rmtree(path.parent)


@FUZZ
@given(hnp.arrays(np.uint8, hnp.array_shapes(min_dims=2, max_dims=3, min_side=1, max_side=40)), st.integers(0, 2000))
def test_read_rgb_real_pngs_cut_anywhere(array, cut):
    """Real PNGs of any shape (gray, RGB, RGBA...), whole or truncated at a random byte."""
    from perception.image_io import read_rgb

    if array.ndim == 3 and array.shape[2] not in (1, 3, 4):
        array = array[..., :3]
    if array.ndim == 3 and array.shape[2] == 1:
        array = array[..., 0]
    data = _png_bytes(array)
    path = _write(".png", data[: cut] if cut < len(data) else data)
    try:
        image = read_rgb(path)
        assert image.shape[:2] == array.shape[:2] and image.shape[2] == 3
    except GraspkitError:
        pass
    finally:
        shutil.rmtree(path.parent)


_ARRAYS = st.one_of(
    hnp.arrays(st.sampled_from([np.uint8, np.uint16, np.float32, np.float64, np.int64, np.bool_]),
               hnp.array_shapes(min_dims=0, max_dims=3, min_side=1, max_side=12),
               elements=None),
    st.just(np.full((8, 8), np.nan, np.float32)),
    st.just(np.full((8, 8), np.inf, np.float32)),
)


@FUZZ
@given(st.dictionaries(st.sampled_from(["rgb", "depth", "K", "extra"]), _ARRAYS, max_size=4))
def test_read_rgbd_random_arrays(arrays):
    from perception.image_io import read_rgbd

    folder = Path(tempfile.mkdtemp())
    path = folder / "capture.npz"
    np.savez(path, **arrays)
    try:
        capture = read_rgbd(path)
        rgb, depth, K = capture["rgb"], capture["depth"], capture["K"]
        assert rgb.shape[:2] == depth.shape and K.shape == (3, 3)
        assert np.isfinite(K).all()
    except GraspkitError:
        pass
    finally:
        shutil.rmtree(folder)


@FUZZ
@given(st.text(max_size=600))
def test_point_cloud_file_random_text(text):
    from graspkit.tasks.shape3d.predictor import Shape3DPredictor

    path = _write(".xyz", text.encode("utf-8", "surrogatepass"))
    try:
        cloud = Shape3DPredictor.cloud_from_file(path)
        assert cloud.ndim == 2 and cloud.shape[1] == 3 and np.isfinite(cloud).all()
    except GraspkitError:
        pass
    finally:
        shutil.rmtree(path.parent)


@FUZZ
@given(st.binary(max_size=3000), st.booleans())
def test_text_dataset_readers_random_bytes(data, votes_broken):
    """One of the two dataset files replaced by random bytes."""
    from datamodules.text_grasps import load_text_grasps

    folder = Path(tempfile.mkdtemp())
    desc, votes = folder / "descriptions", folder / "votes.csv"
    shutil.copy(VOTES, votes)
    shutil.copy(DESCRIPTIONS, desc)
    (votes if votes_broken else desc).write_bytes(data)
    try:
        ds = load_text_grasps(desc, votes)
        assert len(ds.objects) == len(ds.labels) > 0
    except GraspkitError:
        pass
    finally:
        shutil.rmtree(folder)


@pytest.fixture(scope="module")
def text_export(tmp_path_factory):
    from tests.helpers import compose_train
    from graspkit.training import train

    out = tmp_path_factory.mktemp("nb_export")
    train(compose_train(out, "model=text_nb", "task.protocol.n_repeats=1", "task.protocol.n_splits=2"))
    return out / "export"


@functools.lru_cache(maxsize=1)
def _text_predictor(export):
    """One loaded export for every example (loading it is most of an example's time)."""
    from graspkit.tasks.text.predictor import TextPredictor

    return TextPredictor(export)


@settings(max_examples=80, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.text(max_size=400))
@example("UK")  # once summed to 1 + 1.0000000001e-6 after rounding
def test_text_predictor_any_unicode(text_export, text):
    predictor = _text_predictor(text_export)
    try:
        result = predictor.predict(text)
        # probabilities are rounded to 6 decimals, so 4 of them may sum to 1 +- 2e-6
        probabilities = np.array(list(result["probabilities"].values()))
        assert np.isfinite(probabilities).all() and (probabilities >= 0).all()
        assert abs(probabilities.sum() - 1) <= 1e-5
    except GraspkitError:
        pass
