"""Grasp pairs for a point cloud file, written as gripper meshes (numpy only).

    python grasp_file.py scene.ply --out grippers.obj      # or scene.npy (N×3); no file: the demo scene
    python grasp_file.py --pairing physics --n-pairs 10

The cloud must be in a gravity-aligned world frame (+z up), metres (e.g. a
robot base frame). Writes one OBJ with the cloud as points and every returned
gripper (palm, fingers, stem at the open width) as boxes, one group per pair,
best pair first; prints the poses. See ros2_pose_array.md for publishing them.
"""
import argparse

import numpy as np

import partialbigrasp as pbg

# the 12 triangles of a box from gripper_corners() (corner k has sign bits x = k&1, y = k&2, z = k&4)
QUADS = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
TRIS = np.array([t for a, b, c, d in QUADS for t in ((a, b, c), (a, c, d))])


def write_obj(path, cloud, result):
    corners = result.gripper_corners()  # (M, 2, B, 8, 3)
    lines = ["# partialbigrasp: cloud points, then the grippers of each pair (best first)"]
    lines += [f"v {x:.5f} {y:.5f} {z:.5f}" for x, y, z in cloud]
    base = len(cloud) + 1  # OBJ indices are 1-based
    for i, pair in enumerate(corners):
        lines.append(f"g pair_{i:03d}_score_{result.scores[i]:.3f}")
        for box in pair.reshape(-1, 8, 3):
            lines += [f"v {x:.5f} {y:.5f} {z:.5f}" for x, y, z in box]
            lines += [f"f {a + base} {b + base} {c + base}" for a, b, c in TRIS]
            base += 8
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("cloud", nargs="?", help=".ply, .npy (N×3) or 'x y z' text; default: the shipped demo scene")
    ap.add_argument("--out", default="grippers.obj")
    ap.add_argument("--weights", default=None, help="model directory (default: the shipped model)")
    ap.add_argument("--device", default="auto", choices=["auto", "gpu", "cpu"])
    ap.add_argument("--refine", default=None, choices=["local", "global", "none"])
    ap.add_argument("--pairing", default=None, choices=["critic", "physics", "both"])
    ap.add_argument("--n-pairs", type=int, default=None)
    args = ap.parse_args()

    cloud = pbg.demo_cloud() if args.cloud is None else (
        np.load(args.cloud) if args.cloud.endswith(".npy") else pbg.read_cloud(args.cloud))
    engine = pbg.Engine(weights=args.weights, device=args.device)  # load once, reuse for every cloud
    print(f"engine on {engine.device}")
    r = engine.grasp(cloud, refine=args.refine, pairing=args.pairing, n_pairs=args.n_pairs)
    print(r)
    for i in range(min(len(r), 5)):
        print(f"pair {i}: score {r.scores[i]:.3f}, widths {r.widths[i].round(3)}")
        print("  A", r.poses[i, 0].astype(float).round(3).tolist())
        print("  B", r.poses[i, 1].astype(float).round(3).tolist())
    write_obj(args.out, cloud, r)
    print(f"wrote {args.out} ({len(cloud)} points, {len(r)} pairs)")


if __name__ == "__main__":
    main()
