#!/usr/bin/env bash
# candidate B's refine-local runs with a collision term in the MPPI cost (val96, validation off), swept with its refine-none runs
set -euo pipefail
cd /work/main
BIN=target/release/partialbigrasp-eval; M=${M:-/work/runs/candB/model}; D=/work/data/partialbigrasp-v1; C=${C:-/work/runs/candB/model.work/calib}; P=${P:-/work/runs/wc/w}
for w in ${WS:-0.3 1.0}; do
  O=$P$w; mkdir -p $O
  for h in 0 1; do
    nice -n 5 $BIN run --data $D --split val --model $M --refine local --name "refine local, w_collide $w, no validation (val)" \
      --views-per-object 4 --offset $((h * 12)) --limit 12 --gs-pairs 0 --device cpu --set w_collide=$w \
      --set max_outer_occ=1.01 --set min_inner_occ=-1 --set max_cloud_hits=null --set n_pairs_out=1000 --out $O/val_local_novalid_$h.jsonl > $O/run_$h.log 2>&1 &
  done
  wait
  $BIN sweep --runs $O/val_local_novalid_*.jsonl --unrefined $C/val_none_novalid_*.jsonl --fallback --max-cloud-hits 0 --out $O/thresholds.json > $O/thresholds.md
  echo "$(date -u +%T) w=$w done"
done
