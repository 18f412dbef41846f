#!/usr/bin/env bash
# val, view 0 of the 24 val objects, shipped config and three refinement-cost variants; 2 processes per row
# (through tools/eval/run_all.sh's x:NAME rows; the run files here were made by the same `run` calls)
cd "$(dirname "$0")/../../.."
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp/xdg}
SPLIT=val VPO=1 GS=0 DEVICE=cpu RUNS=${RUNS:-/work/runs/val} TABLE_OUT=${TABLE_OUT:-/tmp/refine_cost_val_v2} \
ROWS="x:shipped x:collide03k5 x:cloud1 x:halfsigma x:none" \
ROW_shipped="local" ROW_collide03k5="local --set w_collide=0.3 --set k_outer=5" ROW_cloud1="local --set w_cloud=1.0" \
ROW_halfsigma="local --set sigma_t=[0.005,0.005,0.0025] --set sigma_r=[0.025,0.025,0.025]" ROW_none="none" \
bash tools/eval/run_all.sh
