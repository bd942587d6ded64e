"""Reading images and RGB-D captures with one clear error per bad input."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from perception.errors import GraspkitError

MAX_PIXELS = 40_000_000  # ~ 7000 x 5700; beyond that a scene image is almost surely a mistake
MIN_SIDE = 8


def shrink_to(image: np.ndarray, max_side: int) -> np.ndarray:
    """The image with its longer side at most `max_side` (area interpolation; never enlarged)."""
    scale = max_side / max(image.shape[:2])
    if scale >= 1.0:
        return image
    return cv2.resize(image, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)


def check_rgb(image: np.ndarray, source: str = "image") -> np.ndarray:
    """An HxWx3 uint8 RGB image, or a GraspkitError saying what is wrong with it."""
    if not isinstance(image, np.ndarray):
        raise GraspkitError(f"{source}: expected a NumPy array, got {type(image).__name__}")
    if image.dtype != np.uint8:
        raise GraspkitError(f"{source}: expected 8-bit colour, got dtype {image.dtype}")
    if image.ndim != 3 or image.shape[2] != 3:
        raise GraspkitError(f"{source}: expected an RGB image (H x W x 3), got shape {image.shape}")
    h, w = image.shape[:2]
    if min(h, w) < MIN_SIDE:
        raise GraspkitError(f"{source}: image is {w}x{h}; at least {MIN_SIDE}x{MIN_SIDE} pixels are needed")
    if h * w > MAX_PIXELS:
        raise GraspkitError(f"{source}: image is {w}x{h}, more than {MAX_PIXELS:,} pixels")
    return image


def _check_declared_size(path: Path) -> None:
    """Refuse a huge image from its header, before decoding allocates it."""
    from PIL import Image

    try:
        with Image.open(path) as im:
            w, h = im.size
    except Image.DecompressionBombError:
        raise GraspkitError(f"{path}: image is far too large to decode") from None
    except Exception:
        return  # not readable by Pillow: OpenCV decides below (and reports corrupt files)
    if w * h > MAX_PIXELS:
        raise GraspkitError(f"{path}: image is {w}x{h}, more than {MAX_PIXELS:,} pixels")


def read_rgb(path: str | Path, allow_gray: bool = False) -> np.ndarray:
    """Read an 8-bit colour image file as RGB. Refuses 16-bit, alpha and (unless allowed)
    grayscale files rather than silently converting them: their pixel values mean something else."""
    path = Path(path)
    if not path.is_file():
        raise GraspkitError(f"image not found: {path}")
    if path.stat().st_size == 0:
        raise GraspkitError(f"image file is empty: {path}")
    _check_declared_size(path)
    raw = np.fromfile(str(path), dtype=np.uint8)
    header = cv2.imdecode(raw, cv2.IMREAD_UNCHANGED)
    if header is None:
        raise GraspkitError(f"{path} is not a readable image (corrupt or unsupported format)")
    if header.dtype != np.uint8:
        raise GraspkitError(f"{path}: {header.dtype} image; graspkit expects 8-bit colour images")
    if header.ndim == 2 or header.shape[2] == 1:
        if not allow_gray:
            raise GraspkitError(f"{path}: grayscale image; graspkit expects RGB colour images")
        header = cv2.cvtColor(header.reshape(header.shape[:2]), cv2.COLOR_GRAY2BGR)
    elif header.shape[2] == 4:
        raise GraspkitError(f"{path}: image has an alpha channel; save it as RGB without transparency")
    return check_rgb(np.ascontiguousarray(header[:, :, ::-1]), str(path))


def read_mask(path: str | Path, shape: tuple[int, int] | None = None, what: str = "mask") -> np.ndarray:
    """A binary mask image (PNG, nonzero = inside) as bool; `shape`: the (H, W) it must have;
    `what` names it in the one-line errors."""
    path = Path(path)
    if not path.is_file():
        raise GraspkitError(f"{what} not found: {path}")
    raw = np.fromfile(path, dtype=np.uint8)
    mask = cv2.imdecode(raw, cv2.IMREAD_GRAYSCALE) if raw.size else None
    if mask is None:
        raise GraspkitError(f"{what} {path} is not a readable image")
    if shape is not None and mask.shape != tuple(shape):
        raise GraspkitError(f"{what} {path} is {mask.shape[1]}x{mask.shape[0]}, the image {shape[1]}x{shape[0]}")
    return mask > 0


def read_depth(source, shape: tuple[int, int] | None = None, name: str | None = None) -> np.ndarray:
    """A depth image: a .npy file of float metres, a 16-bit PNG in millimetres, or an array of
    metres (`name` says where it came from); 0, NaN and negative values are no reading. With
    `shape`, it must have that size (its image's)."""
    import cv2

    if isinstance(source, np.ndarray):
        path, depth = Path(name or "depth"), source
        if not np.issubdtype(depth.dtype, np.number):
            raise GraspkitError(f"{path}: depth must be numbers (metres), got {depth.dtype}")
        depth = depth.astype(np.float32)
    else:
        path = Path(source)
        if not path.is_file():
            raise GraspkitError(f"depth image not found: {path}")
        if path.suffix.lower() == ".npy":
            try:
                depth = np.load(path, allow_pickle=False)
            except Exception as exc:
                raise GraspkitError(f"{path} is not a readable .npy depth image ({type(exc).__name__})") from None
            if not np.issubdtype(depth.dtype, np.number):
                raise GraspkitError(f"{path}: depth must be numbers (metres), got {depth.dtype}")
            depth = depth.astype(np.float32)
        elif path.suffix.lower() == ".png":
            raw = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
            if raw is None:
                raise GraspkitError(f"{path} is not a readable PNG depth image")
            if raw.dtype != np.uint16 or raw.ndim != 2:
                raise GraspkitError(f"{path}: a PNG depth image must be 16-bit single-channel millimetres, got {raw.dtype} {raw.shape}")
            depth = raw.astype(np.float32) / 1000.0
        else:
            raise GraspkitError(f"{path}: depth must be .npy (metres) or .png (uint16 millimetres)")
    if depth.ndim != 2:
        raise GraspkitError(f"{path}: a depth image is H x W, not shape {depth.shape}")
    if shape is not None and depth.shape != tuple(shape):
        raise GraspkitError(f"{path}: depth is {depth.shape}, the image is {tuple(shape)}")
    depth = depth.copy()
    depth[~np.isfinite(depth) | (depth <= 0)] = np.nan
    if np.isnan(depth).all():
        raise GraspkitError(f"{path}: depth has no valid reading (all NaN, zero or negative)")
    return depth


def read_npz(path: str | Path, what: str = "capture") -> dict:
    """Every array of an .npz file (no pickles), or a one-line error naming `what` it should be."""
    path = Path(path)
    if not path.is_file():
        raise GraspkitError(f"{what} not found: {path}")
    try:
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except Exception as exc:
        raise GraspkitError(f"{path} is not a readable .npz {what} ({type(exc).__name__})") from None


def read_rgbd(path: str | Path) -> dict:
    """A capture .npz with `rgb` (HxWx3 uint8), `depth` (HxW float metres, NaN = no reading), `K` (3x3)."""
    path = Path(path)
    arrays = read_npz(path, "capture")
    missing = [k for k in ("rgb", "depth", "K") if k not in arrays]
    if missing:
        raise GraspkitError(f"{path}: capture needs keys rgb, depth, K; missing {', '.join(missing)} (has {', '.join(sorted(arrays)) or 'none'})")
    rgb, depth, K = arrays["rgb"], arrays["depth"], arrays["K"]
    check_rgb(rgb, str(path))
    if depth.shape != rgb.shape[:2]:
        raise GraspkitError(f"{path}: depth shape {depth.shape} does not match rgb {rgb.shape[:2]}")
    if not np.issubdtype(depth.dtype, np.floating):
        raise GraspkitError(f"{path}: depth must be float metres, got {depth.dtype}")
    depth = depth.astype(np.float32)
    depth[~np.isfinite(depth) | (depth <= 0)] = np.nan
    if np.isnan(depth).all():
        raise GraspkitError(f"{path}: depth has no valid reading (all NaN or non-positive)")
    if K.shape != (3, 3) or not np.isfinite(K).all() or K[0, 0] <= 0 or K[1, 1] <= 0:
        raise GraspkitError(f"{path}: K must be a finite 3x3 intrinsics matrix with positive focal lengths")
    return {"rgb": rgb, "depth": depth, "K": K.astype(np.float64)}
