#!/usr/bin/env bash
# The rest of the chain for a stage-1 checkpoint of the campaign (issue 30,
# docs/train/campaign.md): the recipe of weights/default/README.md as one command.
#
#   bash tools/train/chain.sh CHECKPOINT OUT        # e.g. weights/campaign64/checkpoint /work/runs/cand40k/model
#
# 1. the grasp heads polished on the checkpoint's frozen global planes
#    (`heads-probe`, one arm at the base model's widths, HP_STEPS steps);
# 2. the start of stage 3 (WORK/hp): those global and grasp tensors, with the
#    `local.*` tensors of LOCAL_FROM and the `critic.*` tensors of CRITIC_FROM
#    (BASE; stage 1 never trains either), BASE's ranker, and BASE's config.json
#    with the network's shapes (`scene_size`, `plane_res`, `net`, `grasp`) taken
#    from CHECKPOINT's config.json (the same as BASE's for a line of BASE's
#    shapes; for a wider line, LOCAL_FROM and CRITIC_FROM must be widened to it
#    first: docs/train/campaign.md, "Through the chain"). LOCAL_FROM is
#    weights/v2-small, as in weights/default's own chain: a local field trained
#    longer grasped worse on val (docs/eval/runs/2026-12-24-stage3_long_val96), so
#    BASE's trained 16² field is not the default start;
# 3. stage 3 on it (S3_TRAIN, by default BASE's train_config_stage3.json: 1,500 steps,
#    cosine, cached planes);
# 4. the ranker on the candidates of WORK/hp (`refine none` dumps: view 0 of the
#    first 80 train and 24 val objects of DATA; stage 3 does not change them);
# 5. OUT = stage 3's model, BASE's config (name NAME), the new ranker; its
#    validation thresholds swept on the 96 v1 val views (tools/eval/calibrate.sh)
#    and written into OUT/config.json.
# Nothing here reads the test split or the held-out meshes. Every intermediate
# and log goes to WORK; `WORK/chain.log` has a line with the time per step.
# A step whose output exists is not run again, so a stopped chain resumes.
#
# Knobs: BASE (weights/default), LOCAL_FROM (weights/v2-small), CRITIC_FROM (BASE), NAME (the config's name; basename of OUT),
# DATA (v2, the training data), VAL_DATA (v1, the calibration views),
# WORK (OUT.work), HP_STEPS (5000), S3_TRAIN (stage 3's trainer config), ARM (BASE's g_lat x hidden).
# About 1.5 hours on 2 cores with nothing else running.
set -euo pipefail
cd "$(dirname "$0")/../.."
[ $# -eq 2 ] || { sed -n 2,31p "$0"; exit 2; }
CK=$1
OUT=$2
BASE=${BASE:-weights/default}
LOCAL_FROM=${LOCAL_FROM:-weights/v2-small}
CRITIC_FROM=${CRITIC_FROM:-$BASE}
NAME=${NAME:-$(basename "$OUT")}
DATA=${DATA:-/work/data/partialbigrasp-v2}
VAL_DATA=${VAL_DATA:-/work/data/partialbigrasp-v1}
WORK=${WORK:-$OUT.work}
HP_STEPS=${HP_STEPS:-5000}
S3_TRAIN=${S3_TRAIN:-$BASE/train_config_stage3.json}
for f in "$CK/model.safetensors" "$CK/config.json" "$BASE/model.safetensors" "$LOCAL_FROM/model.safetensors" "$CRITIC_FROM/model.safetensors" "$BASE/config.json" \
    "$BASE/ranker.safetensors" "$S3_TRAIN" "$DATA/dataset.json" "$VAL_DATA/dataset.json"; do
    [ -f "$f" ] || { echo "chain.sh: missing $f" >&2; exit 2; }
done
if [ -z "${ARM:-}" ]; then
    ARM=$(python3 -c "
import json, sys
g = json.load(open(sys.argv[1]))['grasp']
print(f\"{g['g_lat']}x{g['head_hidden']}\")" "$BASE/config.json")
fi
mkdir -p "$WORK" "$OUT"
LOG=$WORK/chain.log
step() { echo "$(date -u +%FT%TZ) $*" | tee -a "$LOG"; }
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-target}
cargo build --release -p partialbigrasp-train
cargo build --release -p partialbigrasp-eval
T=$CARGO_TARGET_DIR/release/partialbigrasp-train
E=$CARGO_TARGET_DIR/release/partialbigrasp-eval
# config FILE NAME: BASE's config.json with CHECKPOINT's network shapes, named NAME (WORK/hp's and OUT's)
config() {
    python3 - "$BASE/config.json" "$CK/config.json" "$1" "$2" <<'EOF'
import json, sys
c = json.load(open(sys.argv[1]))
k = json.load(open(sys.argv[2]))
for f in ("scene_size", "plane_res", "net", "grasp"):
    c[f] = k[f]
c["name"] = sys.argv[4]
json.dump(c, open(sys.argv[3], "w"), indent=4)
EOF
}
step "chain: CK=$CK OUT=$OUT BASE=$BASE LOCAL_FROM=$LOCAL_FROM CRITIC_FROM=$CRITIC_FROM ARM=$ARM HP_STEPS=$HP_STEPS S3_TRAIN=$S3_TRAIN"

# 1. heads on the frozen planes, with the campaign's stage-1 recipe (its grasp terms)
if [ ! -f "$WORK/hprobe/$ARM/model.safetensors" ]; then
    step "heads-probe"
    "$T" heads-probe --data "$DATA" --model "$CK" --train-config weights/campaign/train_config.json \
        --steps "$HP_STEPS" --eval-every 1000 --eval-views 96 --arms "$ARM" --out "$WORK/hprobe" > "$WORK/hprobe.log" 2>&1
fi

# 2. the start of stage 3
HP=$WORK/hp
if [ ! -f "$HP/model.safetensors" ]; then
    step "assemble $HP"
    mkdir -p "$HP"
    python3 tools/train/swap_tensors.py "$WORK/hprobe/$ARM/model.safetensors" "$LOCAL_FROM/model.safetensors" local. "$WORK/hp_local.safetensors"
    python3 tools/train/swap_tensors.py "$WORK/hp_local.safetensors" "$CRITIC_FROM/model.safetensors" critic. "$HP/model.safetensors.tmp"
    rm "$WORK/hp_local.safetensors"
    cp "$BASE/ranker.safetensors" "$BASE/ranker.json" "$HP/"
    config "$HP/config.json" "$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['name'])" "$BASE/config.json")"
    mv "$HP/model.safetensors.tmp" "$HP/model.safetensors"
fi

# 3. stage 3
if [ ! -f "$WORK/s3/model.safetensors" ]; then
    step "stage 3"
    "$T" train --data "$DATA" --out "$WORK/s3" --init "$HP" --from-stage 3 --to-stage 3 --config "$HP/config.json" \
        --train-config "$S3_TRAIN" --seed 0 --eval-views 96 > "$WORK/s3.log" 2>&1
fi

# 4. the ranker on the model's own candidates (ceiling dumps, refine none)
for part in "train 80 trainA" "val 24 val0"; do
    read -r split limit name <<< "$part"
    if [ ! -f "$WORK/$name.done" ]; then
        step "ceiling dump $name"
        "$E" ceiling --data "$DATA" --split "$split" --views-per-object 1 --limit "$limit" --weights "$HP" \
            --set physics.com_estimate=box --out "$WORK/$name.jsonl" --dump "$WORK/$name.bin" > "$WORK/$name.md" 2> "$WORK/$name.log"
        touch "$WORK/$name.done"
    fi
done
if [ ! -f "$WORK/ranker.done" ]; then
    step "ranker"
    "$T" ranker --weights "$HP" --train "$WORK/trainA.bin" --val "$WORK/val0.bin" --hidden 64 --patience 4 --select ap \
        --epochs 16 --baseline "$BASE" > "$WORK/ranker.log" 2>&1
    touch "$WORK/ranker.done"
fi

# 5. the candidate and its thresholds
cp "$WORK/s3/model.safetensors" "$HP/ranker.safetensors" "$HP/ranker.json" "$OUT/"
config "$OUT/config.json" "$NAME"
cp "$WORK/s3/metrics.json" "$OUT/metrics_stage3.json"
cp "$WORK/s3/train_config.json" "$OUT/train_config_stage3.json"
if [ ! -f "$WORK/calib.done" ]; then
    step "calibrate on val"
    CAND=$OUT
    OUT="$WORK/calib" TABLE="$WORK/thresholds" bash tools/eval/calibrate.sh "$CAND" > "$WORK/calib.log" 2>&1
    touch "$WORK/calib.done"
fi
python3 - "$WORK/thresholds.json" "$OUT/config.json" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
best = s["grid"][s["best"]]
c = json.load(open(sys.argv[2]))
c["inference"]["max_outer_occ"] = best["max_outer"]
c["inference"]["min_inner_occ"] = best["min_inner"]
json.dump(c, open(sys.argv[2], "w"), indent=4)
print(f"thresholds {best['max_outer']} / {best['min_inner']}: val scene success {best['scene_success']:.1f} %, "
      f"FC {best['fc']:.1f} %, PC {best['pc']:.1f} %, pairs on {best['views_with_pairs']} of {s['views']} views")
EOF
step "done: $OUT (trainer val: $WORK/s3/metrics.json; sweep: $WORK/thresholds.md; ranker: $WORK/ranker.log)"
