"""Validation at the refined poses only, or at the refined and the unrefined poses (val, offline; numpy only).

Reads the two validation-off val runs of ../2026-12-21-recalibration_val96/ §2 (RUN_DIR/nvloc.s*.jsonl, refine
local, and RUN_DIR/nvnone.s*.jsonl, refine none; every validated pair written out), re-applies the
engine's validation (both grippers: max outer < mo, max inner > mi, at most 0 observed points in the
body) and its 100-pair cut per view, and prints, for every threshold pair:
  both+fb       a refined pair kept only if it passes at its refined and at its unrefined poses
                (`validate_unrefined`), the unrefined fallback in views where none does;
  none          refine none at the same thresholds;
  refined-only  the engine before `validate_unrefined` (no fallback).
Then the share of views whose best pair is FC and collision-free (top-1), and the mean per view
over the best 10 (top-10), at four threshold pairs. The same pair in both runs is found by its
ranker score (computed before refinement; pairs whose score is not unique in the view are left out).

    python3 grid.py RUN_DIR
"""
import sys
import numpy as np
sys.path.insert(0, __file__.rsplit('/', 2)[0] + '/recalibration_val96')
from rules import load, valid, top, metrics
L,N=load(sys.argv[1],'nvloc'),load(sys.argv[1],'nvnone')
keys=sorted(set(L)&set(N))
matched={}
for k in keys:
    by={}
    for p in N[k]['pairs']: by.setdefault(round(p['score'],6),[]).append(p)
    matched[k]=[(p,by[round(p['score'],6)][0]) for p in L[k]['pairs'] if len(by.get(round(p['score'],6),[]))==1]
res=[]
for mo in [0.15,0.2,0.25,0.3,0.35,0.4]:
  for mi in [-1,0.1,0.2,0.3,0.4,0.5]:
    v=lambda p: valid(p,mo,mi)
    R4={k: top([p for p in N[k]['pairs'] if v(p)]) for k in keys}
    R2={k: top([a for a,b in matched[k] if v(a) and v(b)]) for k in keys}
    F={k:(R2[k] if R2[k] else R4[k]) for k in keys}
    m2=metrics(F); m4=metrics(R4); m1=metrics({k: top([p for p in L[k]['pairs'] if v(p)]) for k in keys})
    res.append((mo,mi,m2,m4,m1))
print("| outer < | inner > | both+fb: FC | PC | FC∧¬PC | scene | views | pairs | none: FC | PC | scene | views | refined-only: FC | PC | scene | views |")
print("|" + "---:|" * 18)
for mo,mi,m2,m4,m1 in sorted(res,key=lambda r:-r[2][3]):
    print(f"| {mo} | {mi} | {m2[0]:.2f} | {m2[1]:.2f} | {m2[2]:.2f} | {m2[3]:.2f} | {m2[4]} | {m2[5]} | {m4[0]:.2f} | {m4[1]:.2f} | {m4[3]:.2f} | {m4[4]} | {m1[0]:.2f} | {m1[1]:.2f} | {m1[3]:.2f} | {m1[4]} |")

def top1(sel):
    return 100*np.mean([ (v[0]['fc'] and not v[0]['pc']) if v else 0 for v in sel.values()])
def topk(sel,n=10):
    return 100*np.mean([ np.mean([p['fc'] and not p['pc'] for p in v[:n]]) if v else 0 for v in sel.values()])
print()
for mo,mi in [(0.2,0.3),(0.25,0.2),(0.2,0.2),(0.25,0.3)]:
    v=lambda p: valid(p,mo,mi)
    R4={k: top([p for p in N[k]['pairs'] if v(p)]) for k in keys}
    R2={k: top([a for a,b in matched[k] if v(a) and v(b)]) for k in keys}
    R1={k: top([p for p in L[k]['pairs'] if v(p)]) for k in keys}
    F2={k:(R2[k] if R2[k] else R4[k]) for k in keys}
    F1={k:(R1[k] if R1[k] else R4[k]) for k in keys}
    print(mo,mi,"top1/top10 success: single+fb %.2f/%.2f both+fb %.2f/%.2f none %.2f/%.2f"%(top1(F1),topk(F1),top1(F2),topk(F2),top1(R4),topk(R4)))

# validation off: the matched pairs refined and unrefined, and how far refinement moved each grasp
pa = [(a, b) for k in keys for a, b in matched[k]]
print(f"\n{len(pa)} matched pairs, validation off: PC refined {100*np.mean([a['pc'] for a, b in pa]):.2f} unrefined "
      f"{100*np.mean([b['pc'] for a, b in pa]):.2f}, FC refined {100*np.mean([a['fc'] for a, b in pa]):.2f} unrefined "
      f"{100*np.mean([b['fc'] for a, b in pa]):.2f}")
D = np.array([np.array(b[g])[:3, :3].T @ (np.array(a[g])[:3, 3] - np.array(b[g])[:3, 3]) for a, b in pa for g in 'ab'])
print("translation by refinement in the unrefined grasp frame, std per axis (mm):", np.round(1000 * D.std(0), 1))
