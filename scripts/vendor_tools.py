"""Vendor the Workshop Tools Dataset's tools into data/workshop_tools/, meshes decimated.

    python scripts/vendor_tools.py ../shared/data/workshop_tools [MAX_TRIANGLES]

Each mesh.ply is decimated to at most MAX_TRIANGLES (default 6000, open3d's quadric decimation) and
written in the dataset's own layout (binary PLY, millimetres, per-face RGBA before the vertex list),
each new face taking the colour of the nearest original face; point-cloud.ply, Inertia.yaml,
Materials.txt and regions.txt are copied unchanged, with the LICENSE. The loader (sim/tools.py) reads
the vendored and the original folders alike. data/workshop_tools/PROVENANCE.md records it.
"""

import shutil
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
COPIED = ("point-cloud.ply", "Inertia.yaml", "Materials.txt", "regions.txt")


def write_ply_faces(path: Path, vertices: np.ndarray, triangles: np.ndarray, colours: np.ndarray, comment: str) -> None:
    header = ("ply\nformat binary_little_endian 1.0\n" + f"comment {comment}\n"
              f"element vertex {len(vertices)}\nproperty float x\nproperty float y\nproperty float z\n"
              f"element face {len(triangles)}\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
              "property uchar alpha\nproperty list uchar int vertex_indices\nend_header\n")
    face = np.zeros(len(triangles), np.dtype([("rgba", "u1", 4), ("n", "u1"), ("idx", "<i4", 3)]))
    face["rgba"][:, :3], face["rgba"][:, 3], face["n"], face["idx"] = colours, 255, 3, triangles
    path.write_bytes(header.encode("ascii") + vertices.astype("<f4").tobytes() + face.tobytes())


def main(source: str, max_triangles: str = "6000") -> None:
    import open3d as o3d
    from scipy.spatial import cKDTree

    from sim.tools import read_ply_faces

    src, dst = Path(source), ROOT / "data" / "workshop_tools"
    dst.mkdir(parents=True, exist_ok=True)
    shutil.copy(src / "LICENSE", dst / "LICENSE")
    for folder in sorted(p for p in src.iterdir() if (p / "mesh.ply").is_file()):
        v, t, c, comment = read_ply_faces(folder / "mesh.ply")
        mesh = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(v), o3d.utility.Vector3iVector(t))
        if len(t) > int(max_triangles):
            mesh = mesh.simplify_quadric_decimation(int(max_triangles))
            mesh.remove_unreferenced_vertices()
        nv, nt = np.asarray(mesh.vertices), np.asarray(mesh.triangles)
        _, nearest = cKDTree(v[t].mean(1)).query(nv[nt].mean(1))
        out = dst / folder.name
        out.mkdir(exist_ok=True)
        write_ply_faces(out / "mesh.ply", nv, nt, c[nearest], f"{comment.strip()}; decimated {len(t)} -> {len(nt)} triangles")
        for name in COPIED:
            if (folder / name).is_file():
                shutil.copy(folder / name, out / name)
        print(f"{folder.name}: {len(t)} -> {len(nt)} triangles")


if __name__ == "__main__":
    main(*sys.argv[1:])
