"""A PyBullet world (DIRECT mode, no GUI): a table, the benchmark's objects, and the scenes of
the VGN/GIGA clutter-removal protocol.

- The table top is z = 0; the workspace is a `workspace` x `workspace` square centred on the
  origin. Objects that come to rest outside it (or off the table) are removed, as VGN does.
- **pile**: objects dropped from `drop_height` with random orientations into a box around the
  workspace centre, which is removed once they rest; **packed**: objects placed upright
  (`sim.objects.upright_rotation`) with a random yaw at random positions, kept only where they
  touch nothing once settled (up to `tries` placements in all, a new random object each time).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sim.config import SimConfig
from sim.objects import MeshAsset


@dataclass
class Body:
    uid: int
    name: str
    asset: MeshAsset  # or sim.vgn.UrdfAsset
    scale: float = 1.0  # VGN's objects are scaled at load


@dataclass
class SceneInfo:
    kind: str
    seed: int
    objects: list[str]  # placed and at rest in the workspace
    tries: int = 0  # placements tried (packed)
    removed: list[str] = field(default_factory=list)  # came to rest outside the workspace


def random_rotation(rng) -> np.ndarray:
    """A uniformly random rotation matrix (from a random unit quaternion)."""
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return quat_to_matrix(q)


def quat_to_matrix(q) -> np.ndarray:
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def matrix_to_quat(R: np.ndarray) -> list[float]:
    from perception.grasp_pose import rotation_to_quaternion

    return rotation_to_quaternion(np.asarray(R, float)).tolist()


def yaw_matrix(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


class World:
    def __init__(self, cfg: SimConfig):
        from perception.native import quiet_c_output

        self.cfg = cfg
        with quiet_c_output():  # PyBullet's C side prints its build time on import and its argv on connect
            import pybullet
            from pybullet_utils.bullet_client import BulletClient

            self.p = BulletClient(connection_mode=pybullet.DIRECT)
        self.p.setTimeStep(cfg.world.time_step)
        self.p.setPhysicsEngineParameter(numSolverIterations=int(cfg.world.solver_iterations), deterministicOverlappingPairs=1)
        self.p.setGravity(0, 0, -9.81)
        self.bodies: dict[int, Body] = {}
        self._shapes: dict[str, int] = {}
        self.time = 0.0
        self.table = self._make_table()

    def _make_table(self) -> int:
        return self._static_box((1.0, 1.0, 0.05), (0, 0, -0.025), friction=self.cfg.world.table_friction)

    def close(self) -> None:
        try:
            self.p.disconnect()
        except Exception:
            pass

    # ------------------------------------------------------------------ bodies
    def _static_box(self, size, position, friction=0.6) -> int:
        half = [s / 2 for s in size]
        shape = self.p.createCollisionShape(self.p.GEOM_BOX, halfExtents=half)
        uid = self.p.createMultiBody(0, shape, -1, list(position))
        self.p.changeDynamics(uid, -1, lateralFriction=friction)
        return uid

    def add_object(self, asset: MeshAsset, R: np.ndarray, position) -> Body:
        """The mesh at rotation R and position (its mesh frame's origin, world). The body's own
        frame sits at its centre of mass (PyBullet puts the mass at the body frame's origin)."""
        com = np.asarray(asset.centre_of_mass, float)
        if asset.name not in self._shapes:
            self._shapes[asset.name] = self.p.createCollisionShape(self.p.GEOM_MESH, fileName=str(asset.collision_path),
                                                                   collisionFramePosition=(-com).tolist())
        o = self.cfg.objects
        R = np.asarray(R, float)
        at = np.asarray(position, float) + R @ com
        uid = self.p.createMultiBody(asset.mass, self._shapes[asset.name], -1, at.tolist(), matrix_to_quat(R))
        self.p.changeDynamics(uid, -1, lateralFriction=o.lateral_friction, spinningFriction=o.spinning_friction,
                              rollingFriction=o.rolling_friction)
        body = Body(uid, asset.name, asset)
        self.bodies[uid] = body
        return body

    def remove(self, uid: int) -> None:
        self.p.removeBody(uid)
        self.bodies.pop(uid, None)

    def pose(self, uid: int) -> np.ndarray:
        """Mesh-to-world 4x4 of an object (the body frame is its centre of mass, see add_object)."""
        pos, quat = self.p.getBasePositionAndOrientation(uid)
        T = np.eye(4)
        T[:3, :3] = quat_to_matrix(quat)
        T[:3, 3] = np.asarray(pos) - T[:3, :3] @ np.asarray(self.bodies[uid].asset.centre_of_mass, float)
        return T

    def lowest_point(self, uid: int) -> float:
        """The lowest point (m above the table) of an object's mesh at its pose (the lift check)."""
        body = self.bodies[uid]
        T = self.pose(uid)
        return float(((body.asset.vertices * body.scale) @ T[:3, :3].T + T[:3, 3])[:, 2].min())

    def posed_meshes(self) -> list[tuple[int, str, np.ndarray, np.ndarray]]:
        """(uid, name, world vertices, triangles) of every object, for the renderer."""
        out = []
        for uid, body in self.bodies.items():
            T = self.pose(uid)
            out.append((uid, body.name, (body.asset.vertices * body.scale) @ T[:3, :3].T + T[:3, 3], body.asset.triangles))
        return out

    # ------------------------------------------------------------------ stepping
    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self.p.stepSimulation()
        self.time += n * self.cfg.world.time_step

    def at_rest(self) -> bool:
        limit = self.cfg.world.rest_speed
        for uid in self.bodies:
            v, w = self.p.getBaseVelocity(uid)
            if np.linalg.norm(v) > limit or np.linalg.norm(w) > 10 * limit:
                return False
        return True

    def settle(self, max_s: float | None = None) -> None:
        """Step until every object rests (checked every 0.1 s), at most `max_s` sim seconds."""
        max_s = self.cfg.world.settle_s if max_s is None else max_s
        chunk = max(int(round(0.1 / self.cfg.world.time_step)), 1)
        for _ in range(int(np.ceil(max_s / 0.1))):
            self.step(chunk)
            if self.at_rest():
                return

    def in_workspace(self, uid: int) -> bool:
        lo, hi = self.p.getAABB(uid)
        centre = (np.asarray(lo) + np.asarray(hi)) / 2
        half = self.cfg.world.workspace / 2
        return bool(abs(centre[0]) <= half and abs(centre[1]) <= half and centre[2] > 0.0)

    def remove_outside(self) -> list[str]:
        gone = [uid for uid in self.bodies if not self.in_workspace(uid)]
        names = [self.bodies[uid].name for uid in gone]
        for uid in gone:
            self.remove(uid)
        return names

    def contacts(self, uid: int, other: int | None = None, max_distance: float = 0.0) -> list:
        """Contact points of body `uid` (with `other`) at most `max_distance` apart: PyBullet also
        lists pairs within its contact margin that do not touch."""
        self.p.performCollisionDetection()
        points = self.p.getContactPoints(bodyA=uid) if other is None else self.p.getContactPoints(bodyA=uid, bodyB=other)
        return [c for c in points if c[8] <= max_distance]

    def save_state(self) -> int:
        return self.p.saveState()

    def restore_state(self, state: int) -> None:
        self.p.restoreState(stateId=state)

    # ------------------------------------------------------------------ scenes
    def generate(self, kind: str, assets: dict[str, MeshAsset], n_objects: int, seed: int, tries: int = 12) -> SceneInfo:
        from perception.errors import GraspkitError

        rng = np.random.default_rng(seed)
        names = sorted(assets)
        if not names:
            raise GraspkitError("no objects to place (the mesh set is empty)")
        chosen = [names[i] for i in rng.integers(len(names), size=n_objects)]
        if kind == "pile":
            info = self._pile([assets[n] for n in chosen], rng, seed)
        elif kind == "packed":  # a new random object for each try, as VGN
            pool = [assets[names[i]] for i in rng.integers(len(names), size=tries)]
            info = self._packed(pool, n_objects, rng, seed)
        elif kind == "single":
            info = self._pile([assets[chosen[0]]], rng, seed, box=False)
        else:
            raise GraspkitError(f"unknown scene type '{kind}' (pile, packed or single)")
        return info

    def _pile(self, chosen: list[MeshAsset], rng, seed: int, box: bool = True) -> SceneInfo:
        w = self.cfg.world
        walls = []
        if box:
            s, t, h = w.box_side, 0.01, 0.15
            for dx, dy, sx, sy in ((s / 2 + t / 2, 0, t, s + 2 * t), (-s / 2 - t / 2, 0, t, s + 2 * t),
                                   (0, s / 2 + t / 2, s, t), (0, -s / 2 - t / 2, s, t)):
                walls.append(self._static_box((sx, sy, h), (dx, dy, h / 2), friction=0.3))
        inner = (w.box_side if box else w.workspace) / 2
        for k, asset in enumerate(chosen):
            R = random_rotation(rng)
            ext = np.ptp(asset.vertices @ R.T, axis=0)
            centre = (asset.vertices @ R.T).mean(0)
            room = max(inner - ext[:2].max() / 2, 0.0)
            xy = rng.uniform(-room, room, 2) if room > 0 else np.zeros(2)
            z = w.drop_height + k * 0.05 + ext[2] / 2
            self.add_object(asset, R, np.array([xy[0], xy[1], z]) - centre)
            self.step(int(0.15 / w.time_step))  # let each drop clear the next one's spawn point
        self.settle()
        for uid in walls:
            self.p.removeBody(uid)
        self.settle()
        removed = self.remove_outside()
        return SceneInfo("pile" if box else "single", seed, [b.name for b in self.bodies.values()], len(chosen), removed)

    def _packed(self, pool: list[MeshAsset], n_objects: int, rng, seed: int) -> SceneInfo:
        w = self.cfg.world
        half = w.workspace / 2
        attempts, k = 0, 0
        while k < n_objects and attempts < len(pool):
            asset = pool[attempts]
            attempts += 1
            R = yaw_matrix(rng.uniform(-np.pi, np.pi)) @ asset.upright
            v = asset.vertices @ R.T
            lo, hi = v.min(0), v.max(0)
            room = half - (hi[:2] - lo[:2]).max() / 2
            xy = rng.uniform(-room, room, 2) if room > 0 else np.zeros(2)
            offset = np.array([xy[0], xy[1], 0.002]) - np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]])
            body = self.add_object(asset, R, offset)
            touching = any(len(self.contacts(body.uid, other)) for other in list(self.bodies) if other != body.uid)
            if touching:
                self.remove(body.uid)
                continue
            self.settle(1.0)
            if any(len(self.contacts(body.uid, other)) for other in list(self.bodies) if other != body.uid) \
                    or not self.in_workspace(body.uid):  # it fell onto another one, or off
                self.remove(body.uid)
                continue
            k += 1
        self.settle()
        removed = self.remove_outside()
        return SceneInfo("packed", seed, [b.name for b in self.bodies.values()], attempts, removed)
