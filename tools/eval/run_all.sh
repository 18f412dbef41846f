#!/usr/bin/env bash
# The whole evaluation in one command (docs/eval/README.md):
#   bash tools/eval/run_all.sh
# Runs every row on the test split (resuming any partial JSONL in $RUNS, default
# target-eval/runs/, not committed: ~3 MB per row),
# then writes docs/eval/tables.{md,json} and the pictures. Environment knobs:
#   DATA  dataset root                       (/work/data/partialbigrasp-v1)
#   PAIRING  critic | physics | both: override the models' pairing (default: each config.json's)
#   VPO   views per object for model rows     (1; 4 = every view)
#   BVPO  views per object for the baseline   (4)
#   GS    pairs simulated per view for GS%    (25, the 25 best-ranked)
#   ROWS  which rows                          ("ours ourspaper none global noresidual noresidualpaper baseline labels diag")
#   TVPO  views per object in the tables      (= VPO, so every row is scored on the same views)
#   DEVICE engine path for model rows: auto | gpu | cpu   (auto)
set -euo pipefail
cd "$(dirname "$0")/../.."
DATA=${DATA:-/work/data/partialbigrasp-v1}
VPO=${VPO:-1}
BVPO=${BVPO:-4}
GS=${GS:-25}
DEVICE=${DEVICE:-auto}
ROWS=${ROWS:-"ours ourspaper none global noresidual noresidualpaper baseline labels diag"}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-target-eval}
cargo build --release -p partialbigrasp-eval
BIN="$CARGO_TARGET_DIR/release/partialbigrasp-eval"
R=${RUNS:-$CARGO_TARGET_DIR/runs}
mkdir -p "$R"
NOTES=()
# the paper's validation thresholds (SPEC §4 step 6); the shipped config.json
# has thresholds calibrated on the val split (docs/eval/README.md#thresholds)
PAPER=(--set max_outer_occ=0.2 --set min_inner_occ=0.7)
model_row() { # name dir refine file [--set k=v ...]
  if [ -f "$2/model.safetensors" ]; then
    "$BIN" run --data "$DATA" --model "$2" --refine "$3" --name "$1" --views-per-object "$VPO" --gs-pairs "$GS" --device "$DEVICE" --out "$R/$4.jsonl" ${PAIRING:+--set pairing=$PAIRING} "${@:5}"
  else
    echo "skipping $1: $2/model.safetensors does not exist" >&2
    NOTES+=(--note "$1=not available (weights not trained: $2 missing)")
  fi
}
start=$(date +%s)
for row in $ROWS; do
  case $row in
    ours) model_row "Ours" weights/default local ours ;;
    ourspaper) model_row "Ours, paper thresholds (0.2 / 0.7)" weights/default local ours_paper "${PAPER[@]}" ;;
    none) model_row "No Refinement" weights/default none no_refinement ;;
    global) model_row "Global Refinement" weights/default global global_refinement ;;
    noresidual) model_row "No Residual" weights/no_residual local no_residual ;;
    noresidualpaper) model_row "No Residual, paper thresholds (0.2 / 0.7)" weights/no_residual local no_residual_paper "${PAPER[@]}" ;;
    diag) [ -f weights/default/model.safetensors ] && "$BIN" run --data "$DATA" --model weights/default --refine none --name "No Refinement, no validation (diagnostic)" --views-per-object "$VPO" --gs-pairs "$GS" --device "$DEVICE" --set max_outer_occ=1.01 --set min_inner_occ=-1 --out "$R/diag_none_novalid.jsonl" ;;
    labels) "$BIN" run --data "$DATA" --method labels --name "Dataset labels (scorer check)" --views-per-object "$BVPO" --gs-pairs "$GS" --out "$R/labels.jsonl" ;;
    baseline) "$BIN" run --data "$DATA" --method baseline --name "Analytic baseline" --views-per-object "$BVPO" --gs-pairs "$GS" --out "$R/baseline.jsonl" ;;
  esac
done
"$BIN" table --runs "$R"/*.jsonl --out docs/eval --views-per-object "${TVPO:-$VPO}" "${NOTES[@]}" \
  --title "## Results on the test split ($(date -u +%F), $(( $(date +%s) - start )) s for this invocation)"
# every view that was run (rows with more views than VPO use them all here)
"$BIN" table --runs "$R"/*.jsonl --out docs/eval/all_views "${NOTES[@]}" --title "## All evaluated views" > /dev/null
for f in "$R"/ours.jsonl "$R"/ours_paper.jsonl "$R"/no_refinement.jsonl "$R"/baseline.jsonl; do
  [ -f "$f" ] || continue
  b=$(basename "$f" .jsonl)
  for ov in obj_00127:0 obj_00020:0 obj_00049:0 obj_00085:0 obj_00151:0; do
    "$BIN" draw --data "$DATA" --run "$f" --object "${ov%%:*}" --view "${ov##*:}" --pairs 15 --out "docs/eval/${b}_${ov%%:*}_v${ov##*:}.png" || true
  done
done
