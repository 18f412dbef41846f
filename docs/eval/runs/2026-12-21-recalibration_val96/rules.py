"""Post-refinement selection rules on val, offline (numpy only).

Reads two validation-off val runs that wrote every validated pair
(`--set max_outer_occ=1.01 --set min_inner_occ=-1 --set max_cloud_hits=null
--set n_pairs_out=1000`), one with `--refine local` (NAME_LOC) and one with
`--refine none` (NAME_NONE), re-applies the engine's validation and its
100-pair cut per view, and prints FC / PC / FC∧¬PC (pooled) and scene success
(mean per view of the FC∧¬PC share, empty views 0) for each rule:

    python3 rules.py RUN_DIR [NAME_LOC NAME_NONE]

The same pair in both runs is found by its ranker score, which is computed
before refinement (pairs whose score is not unique in the view are left out
of the rules that need both poses)."""
import glob, json, sys
import numpy as np

def load(d, name):
    views = {}
    for f in sorted(glob.glob(f'{d}/{name}.s*.jsonl')):
        for line in open(f):
            r = json.loads(line)
            views[(r['object'], r['view'])] = r
    return views

def valid(p, mo=0.25, mi=0.4, hits=0):
    o, c = p['occ'], p['cloud']
    ok = o[0] < mo and o[1] > mi and o[2] < mo and o[3] > mi
    return ok and (hits is None or (c[0] <= hits and c[2] <= hits))

def top(ps, key=lambda p: p['score'], n=100):
    return sorted(ps, key=key, reverse=True)[:n]

def metrics(sel):
    ps = [p for v in sel.values() for p in v]
    n = max(len(ps), 1)
    good = lambda p: p['fc'] and not p['pc']
    return (100 * sum(p['fc'] for p in ps) / n, 100 * sum(p['pc'] for p in ps) / n, 100 * sum(map(good, ps)) / n,
            100 * np.mean([np.mean([good(p) for p in v]) if v else 0.0 for v in sel.values()]),
            sum(1 for v in sel.values() if v), len(ps))

def row(name, sel):
    fc, pc, g, s, nv, n = metrics(sel)
    print(f'| {name} | {fc:.2f} | {pc:.2f} | {g:.2f} | {s:.2f} | {nv} | {n} |')

def main():
    d = sys.argv[1]
    L, N = load(d, sys.argv[2] if len(sys.argv) > 2 else 'nvloc'), load(d, sys.argv[3] if len(sys.argv) > 3 else 'nvnone')
    keys = sorted(set(L) & set(N))
    matched = {}
    for k in keys:
        by = {}
        for p in N[k]['pairs']:
            by.setdefault(round(p['score'], 6), []).append(p)
        matched[k] = [(p, by[round(p['score'], 6)][0]) for p in L[k]['pairs'] if len(by.get(round(p['score'], 6), [])) == 1]
    print(f'{len(keys)} views, {sum(len(v) for v in matched.values())} pairs matched of {sum(len(L[k]["pairs"]) for k in keys)}\n')
    print('| rule | FC % | PC % | FC∧¬PC % | scene succ. % | views | pairs |\n|---|---:|---:|---:|---:|---:|---:|')
    row('refined, 0.25 / 0.4 (the thresholds before)', {k: top([p for p in L[k]['pairs'] if valid(p)]) for k in keys})
    row('refined, 0.25 / 0.4, from the best 200 pairs of the pool only (the old calibration)',
        {k: top([p for p in top(L[k]['pairs'], n=200) if valid(p)]) for k in keys})
    for mo_ in [0.19, 0.2, 0.21]:
        row(f'refined, {mo_} / 0.3', {k: top([p for p in L[k]['pairs'] if valid(p, mo_, 0.3)]) for k in keys})
    row('unrefined, 0.25 / 0.4', {k: top([p for p in N[k]['pairs'] if valid(p)]) for k in keys})
    def pairwise(name, choose, key=lambda p: p['score']):
        row(name, {k: top([x for x in (choose(a, b) for a, b in ms) if x is not None], key) for k, ms in matched.items()})
    mo = lambda p: max(p['occ'][0], p['occ'][2])
    J = lambda p: p['cost'][1] + p['cost'][3]
    pairwise('refined, 0.25 / 0.4, matched pairs only', lambda a, b: a if valid(a) else None)
    pairwise('each pair: refined if valid, else unrefined if valid', lambda a, b: a if valid(a) else (b if valid(b) else None))
    for dlt in [0.0, 0.05, 0.1]:
        pairwise(f'each pair: unrefined if both valid and refinement raised max outer by > {dlt}',
                 lambda a, b, dlt=dlt: (b if mo(a) > mo(b) + dlt else a) if valid(a) and valid(b) else (a if valid(a) else (b if valid(b) else None)))
    pairwise('each pair: unrefined if both valid and J after > J before',
             lambda a, b: (b if J(a) > J(b) else a) if valid(a) and valid(b) else (a if valid(a) else (b if valid(b) else None)))
    for al in [0.5, 2, 8]:
        row(f'refined, 0.25 / 0.4, ranked by score − {al} · (outer A + outer B)',
            {k: top([p for p in L[k]['pairs'] if valid(p)], lambda p, al=al: p['score'] - al * (p['occ'][0] + p['occ'][2])) for k in keys})
    for ch in [2, 5]:
        row(f'refined, 0.25 / 0.4, ≥ {ch} observed points between each gripper\'s fingers',
            {k: top([p for p in L[k]['pairs'] if valid(p) and p['cloud'][1] >= ch and p['cloud'][3] >= ch]) for k in keys})
    for mo_, mi_ in [(0.25, 0.4), (0.2, 0.3)]:
        for fb in [False, True]:
            sel = {}
            for k in keys:
                a = [p for p in L[k]['pairs'] if valid(p, mo_, mi_)]
                if not a and fb:
                    a = [p for p in N[k]['pairs'] if valid(p, mo_, mi_)]
                sel[k] = top(a)
            row(f'refined, {mo_} / {mi_}' + (', unrefined pairs only in views left empty' if fb else ''), sel)
    row('unrefined, 0.2 / 0.3', {k: top([p for p in N[k]['pairs'] if valid(p, 0.2, 0.3)]) for k in keys})

if __name__ == '__main__':
    main()
