"""The benchmark's objects: the project's YCB meshes at true scale, each with a collision shape
from PyBullet's V-HACD convex decomposition (built once, cached under .cache/sim), its mass
from the decomposition's volume, and whether an 8 cm opening can hold it at all."""

from __future__ import annotations

import hashlib
import os
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.cache import cached_file
from perception.errors import GraspkitError
from sim.config import ObjectConfig

DECOMPOSITION_VERSION = 1  # bump when the decomposition's settings or writer change


@dataclass
class MeshAsset:
    name: str
    vertices: np.ndarray  # (V, 3) metres, object frame (the mesh's own: YCB stands z up)
    triangles: np.ndarray  # (F, 3) int32
    collision_path: Path  # V-HACD convex parts (.obj)
    volume: float  # m^3 of the convex parts
    mass: float  # kg
    min_width: float  # m: the smallest extent over all directions (the narrowest the object gets)


@contextmanager
def _quiet_stdout():
    """V-HACD prints its progress from C to file descriptor 1; keep it out of the user's output."""
    import sys

    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


def min_width(vertices: np.ndarray) -> float:
    """The convex hull's minimum width: a convex polytope's width is smallest across one of its
    face normals (the narrowest slot the object passes through)."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(vertices)
    normals = hull.equations[:, :3]
    proj = vertices[hull.vertices] @ normals.T
    return float((proj.max(0) - proj.min(0)).min())


def _obj_volume(path: Path) -> float:
    """Sum of the convex parts' volumes of a V-HACD .obj (each part a closed triangle mesh)."""
    from scipy.spatial import ConvexHull

    verts, parts, current = [], [], []
    for line in path.read_text().splitlines():
        if line.startswith("o "):
            if current:
                parts.append(current)
            current = []
        elif line.startswith("v "):
            verts.append([float(t) for t in line.split()[1:4]])
            current.append(len(verts) - 1)
    if current:
        parts.append(current)
    v = np.asarray(verts)
    total = 0.0
    for idx in parts:
        if len(idx) >= 4:
            try:
                total += ConvexHull(v[idx]).volume
            except Exception:  # a flat sliver part: no volume
                pass
    return total


def decomposition_path(mesh_path: Path, cfg: ObjectConfig, cache_dir: Path) -> Path:
    key = hashlib.sha1(Path(mesh_path).read_bytes() + f"{cfg.vhacd_resolution}/{DECOMPOSITION_VERSION}".encode()).hexdigest()[:12]
    return Path(cache_dir) / f"{Path(mesh_path).stem}_{key}.obj"


def convex_decomposition(mesh_path: Path, cfg: ObjectConfig, cache_dir: Path) -> Path:
    """The mesh's V-HACD parts as .obj, built once per mesh and settings (under a file lock)."""
    import open3d as o3d

    with _quiet_stdout():  # its build time, printed from C on import
        import pybullet

    mesh_path = Path(mesh_path)
    out = decomposition_path(mesh_path, cfg, cache_dir)

    def write(tmp: Path) -> None:
        mesh = o3d.io.read_triangle_mesh(str(mesh_path))
        source = tmp.with_name(tmp.stem + ".source.obj")
        o3d.io.write_triangle_mesh(str(source), mesh, write_vertex_normals=False, write_vertex_colors=False)
        client = pybullet.connect(pybullet.DIRECT)
        try:
            with _quiet_stdout():
                pybullet.vhacd(str(source), str(tmp), str(tmp.with_suffix(".log")), resolution=int(cfg.vhacd_resolution),
                               physicsClientId=client)
        finally:
            pybullet.disconnect(client)
            source.unlink(missing_ok=True)
            tmp.with_suffix(".log").unlink(missing_ok=True)
        if not tmp.is_file() or tmp.stat().st_size == 0:
            raise GraspkitError(f"{mesh_path}: the convex decomposition produced nothing")

    cached_file(out, write)
    return out


def load_asset(mesh_path: Path, cfg: ObjectConfig, cache_dir: Path) -> MeshAsset:
    from perception.render import load_mesh

    mesh = load_mesh(mesh_path)
    vertices = np.asarray(mesh.vertices, np.float64)
    collision = convex_decomposition(mesh_path, cfg, cache_dir)
    volume = _obj_volume(collision)
    mass = float(np.clip(cfg.density * volume, cfg.min_mass, cfg.max_mass))
    return MeshAsset(Path(mesh_path).stem, vertices, np.asarray(mesh.triangles, np.int32), collision, volume, mass,
                     min_width(vertices))


def load_assets(mesh_dir: Path, names: list[str], cfg: ObjectConfig, cache_dir: Path) -> dict[str, MeshAsset]:
    mesh_dir = Path(mesh_dir)
    missing = [n for n in names if not (mesh_dir / f"{n}.ply").is_file()]
    if missing:
        raise GraspkitError(f"meshes not found in {mesh_dir}: {', '.join(missing)}")
    return {n: load_asset(mesh_dir / f"{n}.ply", cfg, cache_dir) for n in names}


def graspable(assets: dict[str, MeshAsset], max_opening: float) -> tuple[dict[str, MeshAsset], list[str]]:
    """(the assets an opening of `max_opening` can hold in some direction, the names left out)."""
    keep = {n: a for n, a in assets.items() if a.min_width < max_opening}
    return keep, sorted(set(assets) - set(keep))
