"""The mesh table of docs/eval/README.md from `partialbigrasp-eval meshes` run files (.jsonl or .jsonl.gz):
views with pairs, pairs, FC %, PC %, FC and not PC %, and the share of pairs with a grasp whose fingers close on nothing.

    python3 docs/eval/runs/2026-12-22-meshes/summary.py docs/eval/runs/2026-12-22-meshes/*.jsonl.gz
"""
import json, gzip, sys
for f in sys.argv[1:]:
    op = gzip.open if f.endswith(".gz") else open
    rows = [json.loads(l) for l in op(f, "rt") if l.strip()]
    P = [p for r in rows for p in r["pairs"]]
    n = max(len(P), 1)
    wp = sum(1 for r in rows if r["pairs"])
    fc = sum(p["fc"] for p in P); pc = sum(p["pc"] for p in P)
    ok = sum(p["fc"] and not p["pc"] for p in P); no = sum(not p["closed"] for p in P)
    print(f"{f.split('/')[-1]:40s} views {wp}/{len(rows)} pairs {len(P)} FC {100*fc/n:.1f} PC {100*pc/n:.1f} FC&!PC {100*ok/n:.1f} closes-on-nothing {100*no/n:.1f}")
