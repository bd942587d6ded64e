"""Robot arms as rendered distractors: the KUKA iiwa and Franka Panda URDFs that ship with
pybullet's data, posed at random joint angles by PyBullet's forward kinematics (DIRECT mode),
their link meshes placed in the world for a ray caster. The arms are scenery, never objects."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

ARMS = {"kuka": "kuka_iiwa/model.urdf", "franka": "franka_panda/panda.urdf"}


@functools.lru_cache(maxsize=64)
def _mesh(path: str) -> tuple[np.ndarray, np.ndarray]:
    import open3d as o3d

    m = o3d.io.read_triangle_mesh(path)
    return np.asarray(m.vertices, np.float64), np.asarray(m.triangles, np.int32)


def _rotation(q) -> np.ndarray:
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def posed_arm(kind: str, base_xyz, base_yaw: float, rng, spread: float = 0.8, reach=None,
              tries: int = 50) -> list[tuple[np.ndarray, np.ndarray]]:
    """(world vertices, triangles) of each link of arm `kind`, its base at `base_xyz` turned by
    `base_yaw` about z, each joint at a random angle within `spread` of its range's middle. With
    `reach` ([[x0, y0, z0], [x1, y1, z1]]), joint draws are repeated (up to `tries`) until the
    last link lies inside that box."""
    from perception.errors import GraspkitError
    from perception.native import quiet_c_output

    with quiet_c_output():
        import pybullet
        import pybullet_data

    if kind not in ARMS:
        raise GraspkitError(f"unknown robot arm '{kind}' ({', '.join(ARMS)})")
    with quiet_c_output():
        client = pybullet.connect(pybullet.DIRECT)
    try:
        q = pybullet.getQuaternionFromEuler([0, 0, base_yaw])
        uid = pybullet.loadURDF(str(Path(pybullet_data.getDataPath()) / ARMS[kind]), list(base_xyz), q,
                                useFixedBase=True, physicsClientId=client)
        n = pybullet.getNumJoints(uid, physicsClientId=client)
        for _ in range(tries):
            for j in range(n):
                info = pybullet.getJointInfo(uid, j, physicsClientId=client)
                if info[2] in (pybullet.JOINT_REVOLUTE, pybullet.JOINT_PRISMATIC):
                    lo, hi = info[8], info[9]
                    if hi <= lo:  # continuous joint
                        lo, hi = -np.pi, np.pi
                    mid, half = (lo + hi) / 2, (hi - lo) / 2 * spread
                    pybullet.resetJointState(uid, j, float(rng.uniform(mid - half, mid + half)), physicsClientId=client)
            tip = np.asarray(pybullet.getLinkState(uid, n - 1, computeForwardKinematics=True, physicsClientId=client)[4])
            if reach is None or (np.asarray(reach[0]) <= tip).all() and (tip <= np.asarray(reach[1])).all():
                break
        out = []
        for shape in pybullet.getVisualShapeData(uid, physicsClientId=client):
            link, geom, scale, path = shape[1], shape[2], shape[3], shape[4]
            if geom != pybullet.GEOM_MESH or not path:
                continue
            if link == -1:
                pos, orn = pybullet.getBasePositionAndOrientation(uid, physicsClientId=client)
            else:
                state = pybullet.getLinkState(uid, link, computeForwardKinematics=True, physicsClientId=client)
                pos, orn = state[4], state[5]
            # the visual's frame in the link frame
            R_l, t_l = _rotation(orn), np.asarray(pos)
            R_v, t_v = _rotation(shape[6]), np.asarray(shape[5])
            v, f = _mesh(path.decode() if isinstance(path, bytes) else path)
            v = (v * np.asarray(scale)) @ R_v.T + t_v
            out.append((v @ R_l.T + t_l, f))
        return out
    finally:
        pybullet.disconnect(client)
