"""Real workshop tools for task-oriented grasping in physics (data/workshop_tools, the Workshop Tools
Dataset's layout: README there). A tool folder holds `mesh.ply` (the CAD surface, millimetres, face
colours), `point-cloud.ply` (2000 surface points in metres with a part label each), `Inertia.yaml`
(mass, centre of mass, inertia about it, a hand-set human grasp frame) and `regions.txt` (per point:
1 use, 2 handover, 0 neither). Any folder of such tool folders is a tool set (`tools.dir=PATH`).

A `ToolAsset` is what the physics needs: the mesh in metres with its face colours, a V-HACD
collision shape (built once into .cache/sim), the real mass, centre of mass and principal inertia.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from perception.errors import GraspkitError

FILES = ("mesh.ply", "point-cloud.ply", "Inertia.yaml", "regions.txt")
TASKS = {"use": 1, "handover": 2}  # the task -> its region's label in regions.txt
MAX_EXTENT = 1.5  # m: a tool longer than this after mm -> m is a mesh in the wrong unit
UNIT_TOLERANCE = 0.05  # the mesh's extent (m) and its point cloud's agree within this share


@dataclass
class ToolAsset:
    name: str
    vertices: np.ndarray  # (V, 3) metres, the mesh frame
    triangles: np.ndarray  # (F, 3) int32
    face_colours: np.ndarray  # (F, 3) uint8
    collision_path: Path  # V-HACD convex parts (.obj, metres)
    mass: float  # kg (Inertia.yaml)
    centre_of_mass: np.ndarray  # (3,) m, mesh frame
    inertia: np.ndarray  # 3x3 kg m^2 about the centre of mass, mesh axes
    points: np.ndarray  # (2000, 3) m, mesh frame
    parts: np.ndarray  # (2000,) the dataset's part label per point
    regions: np.ndarray  # (2000,) 1 use, 2 handover, 0 neither
    grasp_frame: np.ndarray  # 4x4 mesh frame: how a person holds it (the dataset's authors)
    scale: float = 1.0

    def principal(self) -> tuple[np.ndarray, np.ndarray]:
        """(principal moments, 3x3 rotation whose columns are the principal axes in the mesh frame; det +1)."""
        moments, axes = np.linalg.eigh(self.inertia)
        if np.linalg.det(axes) < 0:
            axes[:, 2] *= -1
        return moments, axes

    def region_of(self, p_mesh: np.ndarray, within: float = 0.01) -> np.ndarray:
        """Each point's region: the nearest of the 2000 labelled points' within `within` m, else -1.
        A contact lies on the convex collision shape, which can stand off the real surface; it is
        first moved to the nearest point of the mesh, then labelled."""
        import open3d as o3d
        from scipy.spatial import cKDTree

        p = np.atleast_2d(np.asarray(p_mesh, float))
        scene = o3d.t.geometry.RaycastingScene()
        scene.add_triangles(o3d.core.Tensor(self.vertices.astype(np.float32)), o3d.core.Tensor(self.triangles.astype(np.uint32)))
        on_mesh = scene.compute_closest_points(o3d.core.Tensor(p.astype(np.float32)))["points"].numpy()
        d, k = cKDTree(self.points).query(on_mesh)
        return np.where(d <= within, self.regions[k], -1)


def read_ply_faces(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, str]:
    """(vertices, triangles, face RGB, the header's comments) of a binary little-endian PLY whose faces
    carry red, green, blue, alpha before their vertex list (the dataset's SOLIDWORKS export). Hand-read:
    open3d drops face colours and no PLY reader that keeps them is in the lock."""
    data = Path(path).read_bytes()
    match = next((m for m in (b"end_header\r\n", b"end_header\n") if data.find(m) >= 0), None)  # CRLF headers too
    if not data.startswith(b"ply") or match is None:
        raise GraspkitError(f"{path}: not a PLY file")
    end = data.find(match)
    header = [ln.strip() for ln in data[:end].decode("ascii", "replace").splitlines()]
    if "format binary_little_endian 1.0" not in header:
        raise GraspkitError(f"{path}: expected a binary little-endian PLY (as the dataset's mesh.ply)")
    counts = {ln.split()[1]: int(ln.split()[2]) for ln in header if ln.startswith("element ")}
    face_props = []
    in_face = False
    for ln in header:
        if ln.startswith("element "):
            in_face = ln.split()[1] == "face"
        elif in_face and ln.startswith("property"):
            face_props.append(ln.split()[-1])
    if face_props != ["red", "green", "blue", "alpha", "vertex_indices"]:
        raise GraspkitError(f"{path}: faces must carry red, green, blue, alpha and vertex_indices, not {face_props}")
    body = data[end + len(match):]
    nv, nf = counts.get("vertex", 0), counts.get("face", 0)
    vertex_bytes = nv * 12
    face = np.dtype([("rgba", "u1", 4), ("n", "u1"), ("idx", "<i4", 3)])
    if len(body) < vertex_bytes + nf * face.itemsize:
        raise GraspkitError(f"{path}: truncated ({len(body)} bytes for {nv} vertices and {nf} triangles)")
    vertices = np.frombuffer(body[:vertex_bytes], "<f4").reshape(nv, 3).astype(np.float64)
    faces = np.frombuffer(body[vertex_bytes:vertex_bytes + nf * face.itemsize], face)
    if nf and (faces["n"] != 3).any():
        raise GraspkitError(f"{path}: every face must be a triangle")
    tri = faces["idx"].astype(np.int32)
    if nf and (tri.min() < 0 or tri.max() >= nv):
        raise GraspkitError(f"{path}: a face indexes a vertex that does not exist")
    comments = " ".join(ln[8:] for ln in header if ln.startswith("comment "))
    return vertices, tri, faces["rgba"][:, :3].copy(), comments


def _read_points(path: Path) -> tuple[np.ndarray, np.ndarray]:
    text = path.read_text().splitlines()
    try:
        start = text.index("end_header") + 1
        rows = np.array([[float(v) for v in ln.split()] for ln in text[start:] if ln.strip()])
    except ValueError:
        raise GraspkitError(f"{path}: not the dataset's ASCII point cloud (x y z red green blue segmentation)") from None
    if rows.ndim != 2 or rows.shape[1] != 7:
        raise GraspkitError(f"{path}: expected 7 columns (x y z red green blue segmentation), got {rows.shape}")
    return rows[:, :3], rows[:, 6].astype(int)


def _read_inertia(path: Path) -> dict:
    import yaml

    try:
        body = (yaml.safe_load(path.read_text()) or {}).get("OBJECT") or {}
        out = {"mass": float(body["MASS"]), "com": np.asarray(body["COM_WRT_MESH"], float).reshape(3),
               "inertia": np.asarray(body["INERTIA_WRT_COM"], float).reshape(3, 3),
               "grasp": np.asarray(body["GRASP_WRT_MESH"], float).reshape(4, 4)}
    except (KeyError, TypeError, ValueError, yaml.YAMLError) as exc:
        raise GraspkitError(f"{path}: needs OBJECT with MASS, COM_WRT_MESH, INERTIA_WRT_COM and GRASP_WRT_MESH ({exc})") from None
    if not out["mass"] > 0 or not np.all(np.isfinite(out["inertia"])) or np.linalg.eigvalsh(out["inertia"]).min() <= 0:
        raise GraspkitError(f"{path}: MASS must be positive and INERTIA_WRT_COM positive definite")
    return out


def load_tool(folder: Path, cache_dir: Path, vhacd_resolution: int = 100000) -> ToolAsset:
    """One tool folder as a ToolAsset; a missing or malformed file, or a mesh in the wrong unit, is a
    one-line error naming the file."""
    import open3d as o3d

    from perception.cache import cached_file
    from sim.config import ObjectConfig
    from sim.objects import convex_decomposition

    folder = Path(folder)
    missing = [f for f in FILES if not (folder / f).is_file()]
    if missing:
        raise GraspkitError(f"tool folder {folder} lacks {', '.join(missing)} (each tool needs {', '.join(FILES)})")
    vertices, triangles, colours, _ = read_ply_faces(folder / "mesh.ply")
    vertices = vertices / 1000.0  # the dataset's meshes are in millimetres
    points, parts = _read_points(folder / "point-cloud.ply")
    mesh_extent, cloud_extent = np.ptp(vertices, axis=0).max(), np.ptp(points, axis=0).max()
    if mesh_extent > MAX_EXTENT or abs(mesh_extent - cloud_extent) > UNIT_TOLERANCE * cloud_extent + 0.002:
        raise GraspkitError(f"{folder / 'mesh.ply'}: {mesh_extent:.3g} m long after mm -> m, but its points "
                            f"(point-cloud.ply, metres) span {cloud_extent:.3g} m: mesh.ply must be in millimetres")
    try:
        regions = np.loadtxt(folder / "regions.txt", dtype=int).reshape(-1)
    except ValueError:
        raise GraspkitError(f"{folder / 'regions.txt'}: one integer (0, 1 or 2) per line") from None
    if len(regions) != len(points) or not np.isin(regions, (0, 1, 2)).all():
        raise GraspkitError(f"{folder / 'regions.txt'}: needs one of 0, 1, 2 per point of point-cloud.ply "
                            f"({len(points)}), has {len(regions)} values")
    inertia = _read_inertia(folder / "Inertia.yaml")
    # the collision shape: V-HACD of the mesh in metres, built once per mesh (sim/objects.py's decomposition)
    cache_dir = Path(cache_dir)
    cache_dir.mkdir(parents=True, exist_ok=True)
    key = hashlib.sha1((folder / "mesh.ply").read_bytes()).hexdigest()[:12]
    source = cache_dir / f"tool_{folder.name}_{key}.ply"

    def write(tmp: Path) -> None:
        mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(vertices), o3d.utility.Vector3iVector(triangles))
        o3d.io.write_triangle_mesh(str(tmp), mesh, write_ascii=False)

    cached_file(source, write)  # one builder across parallel jobs (a file lock)
    collision = convex_decomposition(source, ObjectConfig(vhacd_resolution=vhacd_resolution), cache_dir)
    return ToolAsset(folder.name, vertices, triangles, colours, collision, inertia["mass"], inertia["com"],
                     inertia["inertia"], points, parts, regions, inertia["grasp"])


def load_tools(root: Path, cache_dir: Path, names: list[str] | None = None) -> dict[str, ToolAsset]:
    """Every tool folder under `root` (a folder holding any of the tool files), or the ones named."""
    root = Path(root)
    if not root.is_dir():
        raise GraspkitError(f"tools folder not found: {root}")
    found = sorted(p.name for p in root.iterdir() if p.is_dir() and any((p / f).exists() for f in FILES))
    if not found:
        raise GraspkitError(f"no tool folders (each with {', '.join(FILES)}) in {root}")
    names = found if names is None else list(names)
    unknown = [n for n in names if n not in found]
    if unknown:
        raise GraspkitError(f"unknown tool(s) {', '.join(unknown)} in {root} (tools: {', '.join(found)})")
    return {n: load_tool(root / n, cache_dir) for n in names}


def check_task(task: str) -> int:
    if task not in TASKS:
        raise GraspkitError(f"unknown task '{task}' (tasks: {', '.join(TASKS)})")
    return TASKS[task]


# ---------------------------------------------------------------------------------------------- the world
def _tool_world_classes():
    """ToolWorld and ToolHand, defined on first use (they subclass the physics world and VGN's hand)."""
    from sim.gripper import APPROACH_COLLISION, EMPTY, PREGRASP_COLLISION, SLIPPED, SUCCESS, Outcome
    from sim.vgn import MAX_OPENING, PandaHand, to_vgn_tcp
    from sim.world import Body, SceneInfo, World, matrix_to_quat, quat_to_matrix, random_rotation

    class ToolWorld(World):
        """One real tool on the table: its V-HACD shape, its real mass, centre of mass and principal
        inertia (the body frame sits at the centre of mass along the principal axes)."""

        def add_tool(self, asset: ToolAsset, R: np.ndarray, position) -> Body:
            moments, axes = asset.principal()
            com = np.asarray(asset.centre_of_mass, float)
            key = f"tool:{asset.name}"
            if key not in self._shapes:
                self._shapes[key] = self.p.createCollisionShape(
                    self.p.GEOM_MESH, fileName=str(asset.collision_path), collisionFramePosition=(-axes.T @ com).tolist(),
                    collisionFrameOrientation=matrix_to_quat(axes.T))
            R = np.asarray(R, float)
            uid = self.p.createMultiBody(float(asset.mass), self._shapes[key], -1,
                                         (np.asarray(position, float) + R @ com).tolist(), matrix_to_quat(R @ axes))
            o = self.cfg.objects
            self.p.changeDynamics(uid, -1, localInertiaDiagonal=moments.tolist(), lateralFriction=o.lateral_friction,
                                  spinningFriction=o.spinning_friction, rollingFriction=o.rolling_friction)
            body = Body(uid, asset.name, asset)
            self.bodies[uid] = body
            return body

        def pose(self, uid: int) -> np.ndarray:
            """Mesh-to-world 4x4 of a tool (its body frame: the centre of mass, principal axes)."""
            asset = self.bodies[uid].asset
            _, axes = asset.principal()
            pos, quat = self.p.getBasePositionAndOrientation(uid)
            T = np.eye(4)
            T[:3, :3] = quat_to_matrix(quat) @ axes.T
            T[:3, 3] = np.asarray(pos) - T[:3, :3] @ np.asarray(asset.centre_of_mass, float)
            return T

        def posed_meshes(self):
            return [(*m, self.bodies[m[0]].asset.face_colours) for m in super().posed_meshes()]

        def generate(self, kind: str, assets: dict, n_objects: int, seed: int, tries: int = 12) -> SceneInfo:
            """One tool (the first of `assets`) dropped at a random orientation from 3 cm over the table
            at the workspace centre and settled: a seeded stable pose."""
            if kind != "tool" or len(assets) != 1:
                raise GraspkitError(f"the tool world places one tool per round (scene tool), not {kind} with {len(assets)}")
            rng = np.random.default_rng([int(seed), 31])
            asset = next(iter(assets.values()))
            R = random_rotation(rng)
            v = asset.vertices @ R.T
            offset = np.array([0.0, 0.0, 0.03]) - np.array([(v[:, 0].min() + v[:, 0].max()) / 2,
                                                             (v[:, 1].min() + v[:, 1].max()) / 2, v[:, 2].min()])
            self.add_tool(asset, R, offset)
            self.settle()
            return SceneInfo("tool", seed, [asset.name], 1, [])

        def com_height(self, uid: int) -> float:
            return float(self.p.getBasePositionAndOrientation(uid)[0][2])

    class ToolHand(PandaHand):
        """VGN's Panda hand for the tool protocol: a real pre-grasp check, the approach (stopping at a
        contact and closing there), the close, a 10 cm lift straight up and a hold; it records the
        finger contacts after closing in the tool's frame and how far the tool's centre of mass rose."""

        def execute(self, T_world_grasp: np.ndarray, opening: float | None = None, remove: bool = True,
                    on_phase=None) -> Outcome:
            w, p = self.world, self.world.p
            ex, pr = w.cfg.execution, w.cfg.protocol
            phase = on_phase or (lambda name: None)
            T = to_vgn_tcp(T_world_grasp)
            pre = T.copy()
            pre[:3, 3] = T[:3, 3] - ex.pregrasp * T[:3, 2]
            uid = next(iter(w.bodies))
            self.reset(pre)
            phase("pre-grasp")
            try:
                p.performCollisionDetection()
                if self.contacts():
                    return Outcome(PREGRASP_COLLISION)
                steps = self.move_tcp_xyz(T, abort_on_contact=pr.approach == "stop")
                phase("approach")
                touched = bool(self.contacts())
                if touched and not pr.allow_contact:
                    return Outcome(APPROACH_COLLISION, w.bodies[uid].name, steps=steps, contact_on_approach=True)
                steps += self.move(0.0)
                phase("close")
                T_mesh = np.linalg.inv(w.pose(uid))
                points = [c[6] for c in p.getContactPoints(bodyA=self.uid, bodyB=uid) if c[3] in (0, 1)]
                contacts = [(T_mesh[:3, :3] @ np.asarray(q) + T_mesh[:3, 3]).round(5).tolist() for q in points]
                z0 = w.com_height(uid)
                lift = self.tcp()
                lift[:3, 3] += [0.0, 0.0, ex.lift]
                steps += self.move_tcp_xyz(lift, abort_on_contact=False)
                hold = int(round(ex.hold_s / w.cfg.world.time_step))
                w.step(hold)
                phase("lift")
                rise = w.com_height(uid) - z0
                width = self.read()
                held = any(c[3] in (0, 1) for c in p.getContactPoints(bodyA=self.uid, bodyB=uid))
                # held, risen, and the fingers closed on something (neither shut nor stopped where they opened)
                ok = held and rise >= ex.tool_rise and ex.success_opening * MAX_OPENING < width < 0.97 * MAX_OPENING
                cause = SUCCESS if ok else (SLIPPED if contacts else EMPTY)
                return Outcome(cause, w.bodies[uid].name, width, steps + hold, contact_on_approach=touched,
                               contacts_mesh=contacts, com_rise=round(float(rise), 4))
            finally:
                self.remove()

    return ToolWorld, ToolHand


def judge(asset: ToolAsset, outcome, task: str, within: float = 0.01) -> dict:
    """The task-oriented record of one attempt: lifted (the centre of mass rose and the tool stayed
    between the fingers through the hold), right part (every finger contact after closing lands,
    within `within`, on a labelled point of the task's region), success (both)."""
    region = check_task(task)
    contacts = np.asarray(outcome.contacts_mesh or [], float).reshape(-1, 3)
    found = asset.region_of(contacts, within) if len(contacts) else np.zeros(0, int)
    right = bool(len(found)) and bool((found == region).all())
    lifted = outcome.cause == "success"
    return {"task": task, "lifted": lifted, "right_part": right, "success": lifted and right,
            "contact_regions": sorted({int(r) for r in found}), "contacts": len(contacts), "com_rise_m": outcome.com_rise}
