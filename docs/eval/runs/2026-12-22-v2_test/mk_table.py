#!/usr/bin/env python3
"""The table of README.md: the v2 test rows (tables.json written by run_all.sh),
top-pair success and fallback views from the run files, and the same rows on
v1's 96 test views (docs/eval/runs/2026-12-22-both_test/tables.json) beside them.

    python3 mk_table.py V2_TABLES_JSON V1_TABLES_JSON RUNS_DIR
"""
import glob
import gzip
import json
import sys

new = {r["method"]: r for r in json.load(open(sys.argv[1]))["rows"]}
old = {r["method"]: r for r in json.load(open(sys.argv[2]))["rows"]}
runs = sys.argv[3]
rows = [
    ("Ours", "ours", "**Ours** (`refine local`, shipped config)"),
    ("Ours, paper thresholds (0.2 / 0.7)", "ours_paper", "Ours, paper thresholds (0.2 / 0.7)"),
    ("No Refinement", "no_refinement", "No Refinement"),
    ("Global Refinement", "global_refinement", "Global Refinement"),
    ("No Residual", "no_residual", "No Residual (`weights/default_no_residual`, refine local)"),
    ("Analytic baseline", "baseline", "Analytic baseline"),
    ("Dataset labels (scorer check)", "labels", "Dataset labels (scorer check)"),
]


def records(stem, method):
    files = sorted(glob.glob(f"{runs}/{stem}.s*.jsonl*")) or sorted(glob.glob(f"{runs}/{stem}.jsonl*"))
    out = []
    for f in files:
        op = gzip.open if f.endswith(".gz") else open
        with op(f, "rt") as fh:
            out += [json.loads(line) for line in fh]
    return [r for r in out if r["method"] == method]


f = lambda v: "–" if v is None else f"{v:.2f}"
print("| row | FC%↑ | GS%↑ | PC%↓ | Cov.↑ | FC∧¬PC % | scene succ. % | top-pair succ. % | views with pairs (fallback) | pairs | s/view | v1 test, 96 views: FC / PC / scene succ. / views with pairs |")
print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
for key, stem, name in rows:
    r = new.get(key)
    if r is None or r["metrics"] is None:
        print(f"| {name} | not run | | | | | | | | | | |")
        continue
    m = r["metrics"]
    rs = records(stem, key)
    top = 100 * sum(1 for x in rs if x["pairs"] and x["pairs"][0]["fc"] and not x["pairs"][0]["pc"]) / max(len(rs), 1)
    fb = sum(1 for x in rs if x.get("fallback") and x["pairs"])
    o = old.get(key, {}).get("metrics")
    before = f"{f(o['fc'])} / {f(o['pc'])} / {f(o['scene_success'])} / {o['views'] - o['empty_views']}" if o else "–"
    print(
        f"| {name} | {f(m['fc'])} | {f(m['gs'])} | {f(m['pc'])} | {f(m['coverage'])} | {f(m['fc_free'])} | {f(m['scene_success'])} | "
        f"{top:.2f} | {m['views'] - m['empty_views']} ({fb}) | {m['pairs']} | {m['latency_s']:.1f} | {before} |"
    )
