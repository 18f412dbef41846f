#!/usr/bin/env python3
"""Which part of the gripper collides, and whether the cloud saw it coming.

For every returned grasp of a run (JSONL from `partialbigrasp-eval run`), on
the true mesh of the dataset (sampled surface, 200k points; numpy only):
  * which of the evaluator's boxes (fingers at full opening, palm, stem;
    `GripperConfig::collision_boxes`) hold surface points, i.e. collide;
  * the shortest retreat along -approach (2 mm steps, up to 5 cm) that frees it;
  * whether the view's observed cloud has points within m of the palm / stem
    boxes (m = 0, 3, 5, 10, 15 mm), for palm-colliding against palm-free grasps.
A surface sample test: a box wholly inside a thick wall is missed (rare with
1 cm fingers on 0.5-4 cm walls). Usage: collisions.py RUNS_DIR ROW [DATA]
"""
import glob, gzip, json, os, struct, sys
import numpy as np

runs, row = sys.argv[1], sys.argv[2]
D = (sys.argv[3] if len(sys.argv) > 3 else '/work/data/partialbigrasp-v1') + '/objects'
# the gripper of the model that made the run (GripperConfig in config.json)
ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', '..')
g = json.load(open(os.path.join(ROOT, 'weights', 'default', 'config.json')))['gripper']
G = dict(depth=g['depth'], L=g['finger_length'], t=g['finger_thickness'], w=g['finger_width'], W=g['max_width'],
         pd=g['palm_depth'], ph=g['palm_height'], sw=g['stem_width'])
fb, ft, h, t = G['depth'] - G['L'] / 2, G['depth'] + G['L'] / 2, G['W'] / 2, G['t']
BOXES = [('fingerL', (-(h + t / 2), G['depth'], 0), (t / 2, G['L'] / 2, G['w'] / 2)),
         ('fingerR', ((h + t / 2), G['depth'], 0), (t / 2, G['L'] / 2, G['w'] / 2)),
         ('palm', (0, fb - G['pd'] / 2, 0), (h + t, G['pd'] / 2, G['ph'] / 2)),
         ('stem', (0, (fb - G['pd']) / 2, 0), (G['sw'] / 2, (fb - G['pd']) / 2, G['sw'] / 2))]


def records():
    for f in sorted(glob.glob(f'{runs}/{row}.s*.jsonl*')):
        for line in (gzip.open if f.endswith('gz') else open)(f, 'rt'):
            r = json.loads(line)
            if 'pairs' in r:
                yield r


def surface(o, n=200000):
    V, F = [], []
    for line in open(f'{D}/{o}/mesh.obj'):
        s = line.split()
        if s and s[0] == 'v':
            V.append([float(x) for x in s[1:4]])
        elif s and s[0] == 'f':
            F.append([int(x.split('/')[0]) - 1 for x in s[1:4]])
    V, F = np.array(V), np.array(F)
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    rng = np.random.default_rng(0)
    i = rng.choice(len(F), n, p=area / area.sum())
    u, v = rng.random(n), rng.random(n)
    m = u + v > 1
    u[m], v[m] = 1 - u[m], 1 - v[m]
    return a[i] + u[:, None] * (b[i] - a[i]) + v[:, None] * (c[i] - a[i])


def cloud(o, view):
    b = open(f'{D}/{o}/views/view_{view:03d}.safetensors', 'rb').read()
    n = struct.unpack('<Q', b[:8])[0]
    e = json.loads(b[8:8 + n])['cloud']
    lo, hi = e['data_offsets']
    return np.frombuffer(b[8 + n + lo:8 + n + hi], dtype=np.float32).reshape(-1, 3).astype(np.float64)


def local(P, pose):
    M = np.array(pose)
    P = P[np.sum((P - M[:3, 3]) ** 2, axis=1) < 0.04]
    return (P - M[:3, 3]) @ M[:3, :3]


def inside(L, dy=0.0, grow=0.0):
    return [bool(np.any(np.all(np.abs(L - np.array([c[0], c[1] - dy, c[2]])) <= np.array(e) + grow, axis=1))) for _, c, e in BOXES]


grasps, part, retreat, near = 0, {}, [], {m: [0, 0, 0, 0] for m in (0.0, 0.003, 0.005, 0.01, 0.015)}
surf = {}
for r in records():
    o = r['object']
    if o not in surf:
        surf = {o: surface(o)}
    C = cloud(o, r['view'])
    for p in r['pairs']:
        for k in 'ab':
            L, Lc = local(surf[o], p[k]), local(C, p[k])
            grasps += 1
            hit = inside(L)
            if any(hit):
                key = '+'.join(n for (n, _, _), x in zip(BOXES, hit) if x)
                part[key] = part.get(key, 0) + 1
                retreat.append(next((d for d in np.arange(0.002, 0.0501, 0.002) if not any(inside(L, d))), None))
            palm = hit[2] or hit[3]
            for m, c in near.items():
                g = inside(Lc, grow=m)
                c[2 * palm + (g[2] or g[3])] += 1
coll = sum(part.values())
print(f'{row}: {grasps} grasps, {coll} collide ({100 * coll / grasps:.1f} %)')
for k, v in sorted(part.items(), key=lambda x: -x[1]):
    print(f'  {k}: {v}')
freed = [d for d in retreat if d is not None]
if freed:
    q = np.round(100 * np.quantile(freed, [0.25, 0.5, 0.75, 0.9]), 1)
    print(f'  a retreat frees {len(freed)} of {len(retreat)}; retreat quartiles and 90th percentile (cm): {q}')
for m, (fn, fc, cn, cc) in near.items():
    print(f'  observed points within {1000 * m:.0f} mm of the palm/stem: {100 * cc / max(cn + cc, 1):.0f} % of palm-colliding grasps, '
          f'{100 * fc / max(fn + fc, 1):.0f} % of palm-free grasps')
