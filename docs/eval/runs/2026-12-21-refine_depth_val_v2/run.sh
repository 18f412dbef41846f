#!/usr/bin/env bash
# val, view 0 of the 24 val objects (v1 recipe), weights/default: how deep refinement pushes,
# and the palm margin. The shipped and no-refinement rows are ../2026-12-21-refine_cost_val_v2's (same code paths:
# the settings added since default to the old behaviour); copy them into $RUNS to get one table.
cd "$(dirname "$0")/../../.."
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp/xdg}
SPLIT=val VPO=1 GS=0 DEVICE=cpu RUNS=${RUNS:-/work/runs/val_appr} TABLE_OUT=${TABLE_OUT:-/tmp/val_appr} \
ROWS="x:flat x:flatc x:flatr x:k3 x:k6 x:k30 x:so06 x:so10 x:so15 x:pm003 x:pm005 x:pm010" \
ROW_flat="local --set sigma_t=[0.01,0.0005,0.005]" \
ROW_flatc="local --set sigma_t=[0.01,0.0005,0.005] --set w_collide=0.3 --set k_outer=5" \
ROW_flatr="local --set sigma_t=[0.01,0.0005,0.005] --set sigma_r=[0.005,0.05,0.005]" \
ROW_k3="local --set k_inner=3" ROW_k6="local --set k_inner=6" ROW_k30="local --set k_inner=30" \
ROW_so06="local --set standoff=0.006" ROW_so10="local --set standoff=0.01" ROW_so15="local --set standoff=0.015" \
ROW_pm003="local --set palm_margin=0.003" ROW_pm005="local --set palm_margin=0.005" ROW_pm010="local --set palm_margin=0.01" \
bash tools/eval/run_all.sh
