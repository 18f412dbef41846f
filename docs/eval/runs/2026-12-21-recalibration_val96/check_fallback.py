"""The engine's `fallback = unrefined` on val against the offline rule of rules.py
(refined pairs at 0.20 / 0.30; in a view where none passes, the unrefined
pairs that pass): per view, are the returned pairs the same, in order, with
the same outcomes? Then the row's metrics.

    python3 check_fallback.py RUN_DIR_OF_rules.py FALLBACK_RUN_DIR [NAME]"""
import glob, json, sys
import rules

def main():
    d, fd = sys.argv[1], sys.argv[2]
    name = sys.argv[3] if len(sys.argv) > 3 else 'fb'
    L, N, F = rules.load(d, 'nvloc'), rules.load(d, 'nvnone'), rules.load(fd, name)
    same, fell = 0, 0
    for k, r in sorted(F.items()):
        want = rules.top([p for p in L[k]['pairs'] if rules.valid(p, 0.2, 0.3)])
        if not want:
            want = rules.top([p for p in N[k]['pairs'] if rules.valid(p, 0.2, 0.3)])
            fell += 1
        got = r['pairs']
        ok = len(want) == len(got) and all(abs(a['score'] - b['score']) < 1e-6 and a['fc'] == b['fc'] and a['pc'] == b['pc'] for a, b in zip(want, got))
        same += ok
        if not ok:
            print('differs:', k, len(want), len(got))
    print(f'{len(F)} views, {same} as the offline rule predicts, {fell} of them by the fallback')
    print('| rule | FC % | PC % | FC∧¬PC % | scene succ. % | views | pairs |\n|---|---:|---:|---:|---:|---:|---:|')
    rules.row('engine, fallback = unrefined, 0.20 / 0.30', {k: r['pairs'] for k, r in F.items()})

if __name__ == '__main__':
    main()
