#!/usr/bin/env python3
"""Reference timing for `viewplan coverage`: the same visibility predicate (design §3,
conditions 1-5, camera and projector shadow segments) with trimesh for loading and Embree
(embreex) occlusion queries, vectorised with numpy. Used by docs/BENCHMARKS.md to time
viewplan against a peer side by side in one run; never by the tests.

    pip install trimesh embreex numpy
    viewplan coverage MESH --units m --up +y --sphere 200 --out cov.json
    python3 scripts/reference/visibility_embree.py MESH cov.json --units m --up +y

The poses and the sensor are read from viewplan's coverage JSON; the per-face hit counts are
compared with viewplan's and the number of differing faces is printed. The time printed is the
whole process (imports, load, scene build, visibility), as `time` would measure it.
"""
import time

T0 = time.perf_counter()

import argparse  # noqa: E402
import json  # noqa: E402

import numpy as np  # noqa: E402
import trimesh  # noqa: E402
from embreex import rtcore_scene  # noqa: E402
from embreex.mesh_construction import TriangleMesh  # noqa: E402

UNITS = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "in": 0.0254}
# The shortest rotation taking the file's up axis to +z, as viewplan's UpAxis::rotation.
UP = {
    "+z": np.eye(3),
    "+y": np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], float),
    "-y": np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], float),
    "+x": np.array([[0, 0, -1], [0, 1, 0], [1, 0, 0]], float),
    "-x": np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], float),
    "-z": np.array([[1, 0, 0], [0, -1, 0], [0, 0, -1]], float),
}


def cone(points, normals, h_o_d, tan_x, tan_y, near, far, cos_max):
    """Conditions 1-3 for one device at pose h_o_d (4x4, device in object)."""
    r, c = h_o_d[:3, :3], h_o_d[:3, 3]
    q = (points - c) @ r  # rows: R^T (p - c)
    z = q[:, 2]
    ok = (z >= near) & (z <= far) & (z > 0)
    ok &= (np.abs(q[:, 0]) <= tan_x * z) & (np.abs(q[:, 1]) <= tan_y * z)
    u = c - points
    ok &= np.einsum("ij,ij->i", normals, u) >= cos_max * np.linalg.norm(u, axis=1)
    return ok


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mesh")
    ap.add_argument("coverage_json")
    ap.add_argument("--units", default="m")
    ap.add_argument("--up", default="+z")
    ap.add_argument("--scale", type=float, default=1.0)
    a = ap.parse_args()

    mesh = trimesh.load(a.mesh, process=False, force="mesh")
    v = mesh.vertices * UNITS[a.units] @ UP[a.up].T * a.scale
    f = np.asarray(mesh.faces)
    tri = v[f]
    p = tri.mean(axis=1)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1)[:, None]
    eps = 1e-4 * np.linalg.norm(v.max(axis=0) - v.min(axis=0))
    start = p + eps * n

    scene = rtcore_scene.EmbreeScene()
    TriangleMesh(scene, tri.astype(np.float32))

    cov = json.load(open(a.coverage_json))
    s = cov["sensor"]
    cos_max = np.cos(s["max_incidence"])
    near, far = s["depth_of_field"]
    tcx, tcy = np.tan(0.5 * np.array(s["camera"]["fov"]))
    proj = s.get("projector")
    if proj:
        tpx, tpy = np.tan(0.5 * np.array(proj["fov"]))
        ct, st = np.cos(proj["tilt"]), np.sin(proj["tilt"])
        h_c_p = np.array(
            [[ct, 0, st, proj["baseline"]], [0, 1, 0, 0], [-st, 0, ct, 0], [0, 0, 0, 1]]
        )

    hits = np.zeros(len(f), dtype=np.int64)
    for pose in cov["poses"]:
        h_o_c = np.array(pose["camera_in_object"])
        ok = cone(p, n, h_o_c, tcx, tcy, near, far, cos_max)
        if proj:
            h_o_p = h_o_c @ h_c_p
            ok &= cone(p, n, h_o_p, tpx, tpy, 0.0, np.inf, cos_max)
        centres = [h_o_c[:3, 3]] + ([h_o_p[:3, 3]] if proj else [])
        for c in centres:
            idx = np.nonzero(ok)[0]
            if len(idx) == 0:
                break
            o = start[idx].astype(np.float32)
            d = (c - start[idx]).astype(np.float32)  # t in [0, 1] spans the segment
            occluded = scene.run(o, d, dists=np.ones(len(idx), np.float32), query="OCCLUDED")
            ok[idx[np.asarray(occluded) != -1]] = False
        hits += ok

    elapsed = time.perf_counter() - T0
    pairs = len(f) * len(cov["poses"])
    ref = np.array(cov["face_hits"])
    print(
        f"trimesh+embree: {len(f)} faces, {len(cov['poses'])} poses, {elapsed:.3f} s whole "
        f"process, {pairs / elapsed / 1e6:.2f} M face-pose pairs/s; faces whose hit count "
        f"differs from viewplan's: {int((ref != hits).sum())}"
    )


if __name__ == "__main__":
    main()
