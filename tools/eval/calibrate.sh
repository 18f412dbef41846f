#!/usr/bin/env bash
# Calibrates the occupancy-validation thresholds of a model on the VAL split
# (docs/eval/README.md#thresholds):
#   bash tools/eval/calibrate.sh [weights/default]
# Runs the model with validation off and every top pair written out (two
# processes on the CPU reference path, one per half of the val objects), then
# `partialbigrasp-eval sweep` re-applies each threshold pair of the grid and
# picks the one with the best scene success (sweep.rs). Writes docs/eval/thresholds.{md,json};
# copy the choice into the model's config.json (`inference.max_outer_occ`,
# `inference.min_inner_occ`) by hand. Knobs: DATA, VPO (views per val object, 4),
# DEVICE (cpu), OUT (target-eval/calib), TABLE (docs/eval/thresholds: where the .md and .json go).
#
# Every pair the engine validates must be written out, or the sweep sees a
# truncated pool: that is `k_pairs` with critic pairing and `physics.k_pairs`
# (1000 by default) with the physics / learned pairing. Before 2026-12-21 this
# script wrote 200 whatever the pairing, which with the learned ranker left out
# four fifths of the pool (docs/eval/runs/2026-12-21-recalibration_val96/README.md). The cloud
# check is switched off in the run and re-applied by the sweep at the config's
# `max_cloud_hits`.
#
# With `"validate_unrefined": true` in the config (a refined pair must pass at
# its unrefined poses too), the script also runs `refine none` with validation
# off, and the sweep joins the two runs by contact indices (`sweep --unrefined`,
# plus `--fallback` with `"fallback": "unrefined"`). The choice is then the best
# scene success among the grid points that meet issue 11's goals on val (PC at
# most 30 %, below refine none's at the same thresholds, pairs on 90 % of the
# views; sweep.rs, `sweep_both`).
set -euo pipefail
cd "$(dirname "$0")/../.."
MODEL=${1:-weights/default}
DATA=${DATA:-/work/data/partialbigrasp-v1}
VPO=${VPO:-4}
DEVICE=${DEVICE:-cpu}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-target-eval}
OUT=${OUT:-$CARGO_TARGET_DIR/calib}
TABLE=${TABLE:-docs/eval/thresholds}
# the validated pool and the cloud check, from the model's config
read -r POOL HITS BOTH FB < <(python3 -c "
import json, sys
i = json.load(open(sys.argv[1]))['inference']
pool = i.get('k_pairs', 200) if i.get('pairing', 'critic') == 'critic' else i.get('physics', {}).get('k_pairs', 1000)
h = i.get('max_cloud_hits')
print(pool, 'none' if h is None else h, int(bool(i.get('validate_unrefined', False))), int(i.get('fallback', 'none') == 'unrefined'))" "$MODEL/config.json")
SWEEP_HITS=()
[ "$HITS" = none ] || SWEEP_HITS=(--max-cloud-hits "$HITS")
REFINES=(local)
[ "$BOTH" = 1 ] && REFINES=(local none)
cargo build --release -p partialbigrasp-eval
BIN="$CARGO_TARGET_DIR/release/partialbigrasp-eval"
mkdir -p "$OUT"
n=$(python3 -c "import json,sys; print(len(json.load(open('$DATA/dataset.json'))['splits']['val']))")
half=$(( (n + 1) / 2 ))
for refine in "${REFINES[@]}"; do
  for h in 0 1; do
    "$BIN" run --data "$DATA" --split val --model "$MODEL" --refine "$refine" --name "refine $refine, no validation (val)" \
      --views-per-object "$VPO" --offset $((h * half)) --limit "$half" --gs-pairs 0 --device "$DEVICE" \
      --set max_outer_occ=1.01 --set min_inner_occ=-1 --set max_cloud_hits=null --set n_pairs_out="$POOL" --out "$OUT/val_${refine}_novalid_$h.jsonl" &
  done
  wait
done
SWEEP_BOTH=() # after the runs, so that the glob sees their files
if [ "$BOTH" = 1 ]; then
  SWEEP_BOTH=(--unrefined "$OUT"/val_none_novalid_*.jsonl)
  [ "$FB" = 1 ] && SWEEP_BOTH+=(--fallback)
fi
"$BIN" sweep --runs "$OUT"/val_local_novalid_*.jsonl "${SWEEP_BOTH[@]}" "${SWEEP_HITS[@]}" --out "$TABLE.json" | tee "$TABLE.md"
