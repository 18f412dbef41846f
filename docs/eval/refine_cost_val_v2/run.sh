#!/usr/bin/env bash
# val, view 0 of the 24 val objects, shipped config and three refinement-cost variants; 2 processes per row
cd "$(dirname "$0")/../../.."
export XDG_RUNTIME_DIR=/tmp/xdg
E=target/release/partialbigrasp-eval
V=${RUNS:-/work/runs/val}
mkdir -p $V
row() { # name refine args...
  local n=$1 r=$2; shift 2
  for k in 0 1; do
    $E run --data /work/data/partialbigrasp-v1 --split val --model weights/default --refine $r --device cpu \
      --views-per-object 1 --gs-pairs 0 --offset $((k*12)) --limit 12 --name "$n" --out $V/$n.s$k.jsonl "$@" > $V/$n.s$k.log 2>&1 &
  done
  wait
  date -u +%T; echo "done $n"
}
date -u +%T; echo start
row shipped local
row collide03k5 local --set w_collide=0.3 --set k_outer=5
row cloud1 local --set w_cloud=1.0
row halfsigma local --set 'sigma_t=[0.005,0.005,0.0025]' --set 'sigma_r=[0.025,0.025,0.025]'
row none none
