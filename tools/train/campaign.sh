#!/usr/bin/env bash
# The stage-1 training campaign of issue 30: starts it, or resumes it exactly
# (model, Adam state, step; batches are seeded by the step), in the background,
# niced, on this machine's cores. Every session runs this first and commits
# weights/campaign before it stops (tools/train/README.md, "The campaign").
#
#   bash tools/train/campaign.sh            # start or resume; returns at once
#   bash tools/train/campaign.sh stop       # SIGTERM: the step in progress ends, a checkpoint is written
#   bash tools/train/campaign.sh status     # last progress line, last curve row
#
# Settings come from $OUT/recipe.json (network + trainer), so a resume always
# trains what the run started with. OUT defaults to the campaign's current line,
# weights/campaign64w08 (the 12-channel line's planes with the grasp heads' queries
# reaching 0.08 m, since 2026-12-24 evening); weights/campaign64w (64² planes with
# c_vec 12, its cosine complete at step 40,000), weights/campaign64 (c_vec 8, complete
# at step 40,000) and weights/campaign (the 32² run, stopped at step 45,401) are the
# lines before it. DATA is the v2 dataset
# (tools/data: `partialbigrasp-data generate --out $DATA --recipe v2 --threads 2`).
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${OUT:-weights/campaign64w08}
DATA=${DATA:-/work/data/partialbigrasp-v2}
BIN=${BIN:-target/release/partialbigrasp-train}
LOG=${LOG:-/tmp/partialbigrasp-campaign-$(echo "$OUT" | tr / _).log}
PIDF=${PIDF:-/tmp/partialbigrasp-campaign-$(echo "$OUT" | tr / _).pid}
case "${1:-start}" in
stop)
    if [ -f "$PIDF" ] && kill -0 "$(cat "$PIDF")" 2>/dev/null; then
        kill -TERM "$(cat "$PIDF")"
        while kill -0 "$(cat "$PIDF")" 2>/dev/null; do sleep 1; done
        echo "stopped; checkpoint in $OUT/checkpoint"
    else
        echo "no campaign running"
    fi
    exit 0
    ;;
status)
    tail -n 2 "$LOG" 2>/dev/null || true
    tail -n 1 "$OUT/logs/curve.csv" 2>/dev/null || true
    exit 0
    ;;
start) ;;
*)
    echo "usage: campaign.sh [start|stop|status]" >&2
    exit 2
    ;;
esac
if [ -f "$PIDF" ] && kill -0 "$(cat "$PIDF")" 2>/dev/null; then
    echo "the campaign is already running (pid $(cat "$PIDF"))" >&2
    exit 1
fi
# a fresh machine has neither the binaries nor the dataset (it lives outside the repository): the
# background job below builds and generates them first (about 10 + 15 min on 2 cores), then trains
PREP=()
if [ ! -f "$DATA/dataset.json" ]; then
    echo "no dataset at $DATA: the background job generates it first (--recipe v2, tools/data/README.md)"
    PREP+=("cargo build --release -p partialbigrasp-data && nice -n 5 target/release/partialbigrasp-data generate --out '$DATA' --recipe v2 --threads 2")
fi
[ -x "$BIN" ] || PREP+=("cargo build --release -p partialbigrasp-train")
R="$OUT/recipe.json"
[ -f "$R" ] || { echo "no $R" >&2; exit 1; }
get() { python3 -c "import json,sys; print(json.load(open('$R'))[sys.argv[1]])" "$1"; }
# "net" / "train": a preset name (small, sharp, paper) or an object of fields (a JSON file for the trainer)
arg() { python3 -c "
import json, sys, tempfile
v = json.load(open('$R'))[sys.argv[1]]
if isinstance(v, str):
    print(v)
else:
    f = tempfile.NamedTemporaryFile('w', suffix='.json', delete=False); json.dump(v, f); print(f.name)" "$1"; }
NET=$(arg net); TC=$(arg train)
ARGS=(train --data "$DATA" --out "$OUT" --config "$NET" --train-config "$TC" --seed "$(get seed)"
      --to-stage 1 --eval-views "$(get eval_views)" --eval-every "$(get eval_every)")
if [ -f "$OUT/checkpoint/state.json" ]; then
    ARGS+=(--resume)
elif [ "$(get init)" != "None" ] && [ -n "$(get init)" ]; then
    ARGS+=(--init "$(get init)" --from-stage 1)
fi
mkdir -p "$OUT/logs"
echo "$(date -u +%FT%TZ) start: $BIN ${ARGS[*]}" >> "$OUT/logs/sessions.log"
Q=$(printf '%q ' "$BIN" "${ARGS[@]}")
PRE=""
for c in "${PREP[@]}"; do PRE+="$c && "; done
# exec: the pid file names the trainer itself, so `stop` signals it (SIGTERM → checkpoint)
nohup bash -c "${PRE}exec nice -n 10 $Q" >> "$LOG" 2>&1 &
echo $! > "$PIDF"
echo "campaign running (pid $!), log $LOG"
