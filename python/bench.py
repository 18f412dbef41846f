"""Latency of the Python call against the CLI's engine on the demo scene.

    python python/bench.py --scenes 3 --refine none local

For each refinement: the `partialbigrasp bench --json` end-to-end latency (the
Rust engine in the CLI's process: untimed engine, mean over scenes after a
warm-up) and the same scenes through `partialbigrasp.Engine.grasp` (one
engine, one warm-up call, then `--scenes` timed calls with perf_counter), on
the same adapter, printed side by side with their ratio.
"""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import time

import partialbigrasp as pbg

ROOT = pathlib.Path(__file__).resolve().parents[1]
CLI = pathlib.Path(os.environ.get("PARTIALBIGRASP_CLI", ROOT / "target" / "release" / "partialbigrasp"))

ap = argparse.ArgumentParser()
ap.add_argument("--scenes", type=int, default=3)
ap.add_argument("--refine", nargs="+", default=["none", "local"])
ap.add_argument("--device", default="auto")
a = ap.parse_args()

engine = pbg.Engine(weights=str(ROOT / "weights" / "default"), device=a.device)
cloud = pbg.demo_cloud()
print(f"device: {engine.device}")
print("| refine | CLI engine mean s (bench) | Python call mean s | p50 s | Python / CLI |")
print("|---|---|---|---|---|")
for refine in a.refine:
    out = subprocess.run([str(CLI), "bench", "--json", "--scenes", str(a.scenes), "--warmup", "1", "--cpu-scenes", "0",
                          "--refine", refine, "--device", a.device], check=True, capture_output=True, text=True).stdout
    doc = json.loads(out[out.index("{"):])
    cli_mean = doc["latency_s"]["mean"]
    engine.grasp(cloud, refine=refine)  # warm-up (pipeline compilation, first allocations)
    ts = []
    for s in range(a.scenes):
        t0 = time.perf_counter()
        engine.grasp(cloud, refine=refine, seed=s)
        ts.append(time.perf_counter() - t0)
    py = statistics.mean(ts)
    print(f"| {refine} | {cli_mean:.3f} | {py:.3f} | {statistics.median(ts):.3f} | {py / cli_mean:.3f} |")
