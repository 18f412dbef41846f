#!/usr/bin/env bash
# The whole evaluation in one command (docs/eval/README.md):
#   bash tools/eval/run_all.sh
# Runs every row on the test split (or $SPLIT; resuming any partial JSONL in $RUNS, default
# target-eval/runs/, not committed: ~3 MB per row),
# then writes docs/eval/tables.{md,json} and the pictures. Environment knobs:
#   DATA  dataset root                       (/work/data/partialbigrasp-v1)
#   SPLIT which split: test | val | train    (test; choose settings on val, SPEC §9)
#   PAIRING  critic | physics | both | learned: override the models' pairing (default: each config.json's)
#   VPO   views per object for model rows     (4 = every view)
#   PS_VPO views per object for the per-sample row (1: it costs ~8x a per-iteration row)
#   BVPO  views per object for the baseline   (4)
#   GS    pairs simulated per view for GS%    (25, the 25 best-ranked)
#   SLICES parallel processes per row, each a contiguous slice of the split's objects (2)
#   PAIR_REFINE refinement of the pairing rows (none)
#   ROWS  which rows                          ("ours ourspaper none global persample noresidual
#         noresidualpaper pair_critic pair_physics pair_both baseline labels diag");
#         a row `x:NAME` runs weights/default with the arguments in $ROW_NAME, e.g.
#         ROWS="x:flat" ROW_flat="local --set sigma_t=[0.01,0.0005,0.005]" (refine first);
#         MODEL_NAME=DIR runs that row with the model directory DIR instead
#   TVPO  views per object in the tables      (every view run)
#   TABLE_OUT where tables.{md,json} go       (docs/eval; the pictures always go to docs/eval)
#   DEVICE engine path for model rows: auto | gpu | cpu   (auto)
#   EVAL  a built partialbigrasp-eval binary (default: build it into $CARGO_TARGET_DIR)
set -euo pipefail
cd "$(dirname "$0")/../.."
DATA=${DATA:-/work/data/partialbigrasp-v1}
SPLIT=${SPLIT:-test}
VPO=${VPO:-4}
PS_VPO=${PS_VPO:-1}
BVPO=${BVPO:-4}
GS=${GS:-25}
SLICES=${SLICES:-2}
PAIR_REFINE=${PAIR_REFINE:-none}
DEVICE=${DEVICE:-auto}
ROWS=${ROWS:-"ours ourspaper none global persample noresidual noresidualpaper pair_critic pair_physics pair_both baseline labels diag"}
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-target-eval}
if [ -z "${EVAL:-}" ]; then
  cargo build --release -p partialbigrasp-eval
  EVAL="$CARGO_TARGET_DIR/release/partialbigrasp-eval"
fi
R=${RUNS:-$CARGO_TARGET_DIR/runs}
mkdir -p "$R"
NOTES=()
N_OBJ=$(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['splits'][sys.argv[2]]))" "$DATA/dataset.json" "$SPLIT")
PER=$(( (N_OBJ + SLICES - 1) / SLICES ))
# the paper's validation thresholds (SPEC §4 step 6); the shipped config.json
# has thresholds calibrated on the val split (docs/eval/README.md#thresholds)
PAPER=(--set max_outer_occ=0.2 --set min_inner_occ=0.7)
NOVALID=(--set max_outer_occ=1.01 --set min_inner_occ=-1 --set max_cloud_hits=null)
# sliced NAME FILE VPO ARGS...: one `run` per slice of objects, in parallel,
# into FILE.sK.jsonl (the table merges rows by name); each slice resumes
sliced() {
  local name=$1 file=$2 vpo=$3; shift 3
  local pids=() k
  for ((k = 0; k < SLICES; k++)); do
    "$EVAL" run --data "$DATA" --split "$SPLIT" --name "$name" --views-per-object "$vpo" --gs-pairs "$GS" \
      --offset $((k * PER)) --limit "$PER" --out "$R/$file.s$k.jsonl" "$@" > "$R/$file.s$k.log" 2>&1 &
    pids+=($!)
  done
  for p in "${pids[@]}"; do wait "$p" || { echo "row $name: a slice failed, see $R/$file.s*.log" >&2; exit 1; }; done
}
model_row() { # name dir refine file vpo [--set k=v ...]
  if [ -f "$2/model.safetensors" ]; then
    sliced "$1" "$4" "$5" --model "$2" --refine "$3" --device "$DEVICE" ${PAIRING:+--set pairing=$PAIRING} "${@:6}"
  else
    echo "skipping $1: $2/model.safetensors does not exist" >&2
    NOTES+=(--note "$1=not available (weights not trained: $2 missing)")
  fi
}
start=$(date +%s)
for row in $ROWS; do
  echo "$(date -u +%T) row $row" >&2
  case $row in
    ours) model_row "Ours" weights/default local ours "$VPO" ;;
    ourspaper) model_row "Ours, paper thresholds (0.2 / 0.7)" weights/default local ours_paper "$VPO" "${PAPER[@]}" ;;
    none) model_row "No Refinement" weights/default none no_refinement "$VPO" ;;
    global) model_row "Global Refinement" weights/default global global_refinement "$VPO" ;;
    persample) model_row "Ours, per-sample local field (the paper's)" weights/default local ours_per_sample "$PS_VPO" --set local_field=per_sample ;;
    noresidual) model_row "No Residual" weights/default_no_residual local no_residual "$VPO" ;;
    noresidualpaper) model_row "No Residual, paper thresholds (0.2 / 0.7)" weights/default_no_residual local no_residual_paper "$VPO" "${PAPER[@]}" ;;
    pair_critic|pair_physics|pair_both)
      p=${row#pair_}
      PAIRING= model_row "Pairing: $p (refine $PAIR_REFINE)" weights/default "$PAIR_REFINE" "pairing_${p}_$PAIR_REFINE" "$VPO" --set pairing="$p" ;;
    diag) model_row "No Refinement, no validation (diagnostic)" weights/default none diag_none_novalid "$VPO" "${NOVALID[@]}" ;;
    labels) "$EVAL" run --data "$DATA" --split "$SPLIT" --method labels --name "Dataset labels (scorer check)" --views-per-object "$BVPO" --gs-pairs "$GS" --out "$R/labels.jsonl" ;;
    baseline) sliced "Analytic baseline" baseline "$BVPO" --method baseline ;;
    x:*)
      v="ROW_${row#x:}"
      [ -n "${!v:-}" ] || { echo "row $row: set $v to '<refine> [--set k=v ...]'" >&2; exit 1; }
      m="MODEL_${row#x:}"
      read -r -a a <<< "${!v}"
      model_row "${row#x:}" "${!m:-weights/default}" "${a[0]}" "${row#x:}" "$VPO" "${a[@]:1}" ;;
    *) echo "unknown row $row" >&2; exit 1 ;;
  esac
done
"$EVAL" table --runs "$R"/*.jsonl --out "${TABLE_OUT:-docs/eval}" ${TVPO:+--views-per-object $TVPO} "${NOTES[@]}" \
  --title "## Results on the $SPLIT split ($(date -u +%F), $(( $(date +%s) - start )) s for this invocation)"
[ "$SPLIT" = test ] || exit 0 # the pictures are of test views
for b in ours ours_paper no_refinement baseline; do
  ls "$R/$b".*jsonl > /dev/null 2>&1 || continue
  for ov in obj_00127:0 obj_00020:0 obj_00049:0 obj_00085:0 obj_00151:0; do
    for f in "$R/$b".*jsonl; do
      grep -q "\"object\":\"${ov%%:*}\",[^}]*\"view\":${ov##*:}," "$f" || continue
      "$EVAL" draw --data "$DATA" --run "$f" --object "${ov%%:*}" --view "${ov##*:}" --pairs 15 --out "docs/eval/${b}_${ov%%:*}_v${ov##*:}.png" || true
    done
  done
done
