"""The benchmark's objects: the project's YCB meshes at true scale, each with a collision shape
from PyBullet's V-HACD convex decomposition (built once, cached under .cache/sim), its mass
from the decomposition's volume, and whether an 8 cm opening can hold it at all."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.cache import cached_file
from perception.errors import GraspkitError
from perception.native import quiet_c_output
from sim.config import ObjectConfig

DECOMPOSITION_VERSION = 2  # bump when the decomposition, its writer or its properties (.json) change


@dataclass
class MeshAsset:
    name: str
    vertices: np.ndarray  # (V, 3) metres, object frame (the mesh's own: YCB stands z up)
    triangles: np.ndarray  # (F, 3) int32
    collision_path: Path  # V-HACD convex parts (.obj)
    volume: float  # m^3 of the convex parts
    mass: float  # kg
    min_width: float  # m: the smallest extent over all directions (the narrowest the object gets)
    upright: np.ndarray = None  # 3x3: the rotation that stands the mesh upright (packed scenes)
    centre_of_mass: np.ndarray = None  # (3,) mesh frame: the convex parts' volume centroid


def min_width(vertices: np.ndarray) -> float:
    """The convex hull's minimum width: a convex polytope's width is smallest across one of its
    face normals (the narrowest slot the object passes through)."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(vertices)
    normals = hull.equations[:, :3]
    proj = vertices[hull.vertices] @ normals.T
    return float((proj.max(0) - proj.min(0)).min())


def stands(vertices: np.ndarray, R: np.ndarray, tolerance: float = 0.003) -> bool:
    """Whether the mesh rotated by R rests on the table without tipping: its centroid lies over
    the support polygon of its lowest points (within `tolerance` of the bottom)."""
    from scipy.spatial import Delaunay, QhullError

    v = vertices @ R.T
    bottom = v[v[:, 2] < v[:, 2].min() + tolerance][:, :2]
    try:
        return bool(Delaunay(bottom).find_simplex(v[:, :2].mean(0)) >= 0)
    except (QhullError, ValueError):  # a point or a line: nothing to stand on
        return False


def upright_rotation(vertices: np.ndarray) -> np.ndarray:
    """How the mesh stands upright: its own frame (YCB's z up) where it stands that way, else its
    longest principal axis turned vertical where that stands, else its own frame (balls, and
    shapes with no upright pose, roll or tip into whatever rest the physics finds)."""
    if stands(vertices, np.eye(3)):
        return np.eye(3)
    centred = vertices - vertices.mean(0)
    axes = np.linalg.svd(centred, full_matrices=False)[2]  # rows: principal axes, longest first
    long = axes[0]
    z = np.array([0.0, 0.0, 1.0])
    for sign in (1, -1):
        a = sign * long
        v = np.cross(a, z)
        c = float(a @ z)
        if np.linalg.norm(v) < 1e-9:
            R = np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
        else:
            vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
            R = np.eye(3) + vx + vx @ vx * (1 / (1 + c))
        if stands(vertices, R):
            return R
    return np.eye(3)


def _parts_mass_properties(path: Path) -> tuple[float, np.ndarray]:
    """(volume, volume centroid) of a V-HACD .obj's convex parts (each a closed hull)."""
    from scipy.spatial import ConvexHull, QhullError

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
    total, moment = 0.0, np.zeros(3)
    for idx in parts:
        if len(idx) < 4:
            continue
        try:
            hull = ConvexHull(v[idx])
        except QhullError:  # a flat sliver part: no volume
            continue
        # the hull's centroid: tetrahedra from its first vertex over its facets
        p0 = v[idx][hull.vertices[0]]
        for simplex in hull.simplices:
            a, b, c = v[idx][simplex]
            vol = abs(np.dot(a - p0, np.cross(b - p0, c - p0))) / 6.0
            moment += vol * (p0 + a + b + c) / 4.0
        total += hull.volume
    centroid = moment / total if total > 0 else v.mean(0)
    return total, centroid


def decomposition_path(mesh_path: Path, cfg: ObjectConfig, cache_dir: Path) -> Path:
    key = hashlib.sha1(Path(mesh_path).read_bytes() + f"{cfg.vhacd_resolution}/{DECOMPOSITION_VERSION}".encode()).hexdigest()[:12]
    return Path(cache_dir) / f"{Path(mesh_path).stem}_{key}.obj"


def convex_decomposition(mesh_path: Path, cfg: ObjectConfig, cache_dir: Path) -> Path:
    """The mesh's V-HACD parts as .obj, built once per mesh and settings (under a file lock)."""
    import open3d as o3d

    with quiet_c_output():  # its build time, printed from C on import
        import pybullet

    mesh_path = Path(mesh_path)
    out = decomposition_path(mesh_path, cfg, cache_dir)

    def write(tmp: Path) -> None:
        mesh = o3d.io.read_triangle_mesh(str(mesh_path))
        source = tmp.with_name(tmp.stem + ".source.obj")
        o3d.io.write_triangle_mesh(str(source), mesh, write_vertex_normals=False, write_vertex_colors=False)
        client = pybullet.connect(pybullet.DIRECT)
        try:
            with quiet_c_output():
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
    import json

    from perception.render import load_mesh

    mesh = load_mesh(mesh_path)
    vertices = np.asarray(mesh.vertices, np.float64)
    collision = convex_decomposition(mesh_path, cfg, cache_dir)

    def write(tmp: Path) -> None:  # what the physics needs of the shape, computed once beside its parts
        volume, centre = _parts_mass_properties(collision)
        tmp.write_text(json.dumps({"volume": volume, "centre_of_mass": centre.tolist(), "min_width": min_width(vertices),
                                   "upright": upright_rotation(vertices).tolist()}))

    props = json.loads(cached_file(collision.with_suffix(".json"), write).read_text())
    mass = float(np.clip(cfg.density * props["volume"], cfg.min_mass, cfg.max_mass))
    return MeshAsset(Path(mesh_path).stem, vertices, np.asarray(mesh.triangles, np.int32), collision, props["volume"],
                     mass, props["min_width"], np.asarray(props["upright"]), np.asarray(props["centre_of_mass"]))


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
