#!/usr/bin/env bash
# One-shot GPU check for a lent machine (x86-64, NVIDIA, no network, maybe no
# Vulkan loader): loaders, adapters, the engine test binary's GPU-vs-CPU tests,
# and `bench --json` for the shipped and the paper config. Uses PREBUILT
# binaries (no cargo there). Everything goes under $OUT (default ./gpu-check-out),
# at most 7 files. Ends within $BUDGET s (default 480) plus a few seconds.
# See tools/README-gpu-check.md.
#
# Knobs (env): GPU_NAME (-> WGPU_ADAPTER_NAME), WGPU_BACKEND (default vulkan),
# BIN, TEST_BIN, TEST_FILTER (libtest filter, e.g. parity::linear), TEST_THREADS (4),
# SCENES (3), WARMUP (1), CPU_SCENES (1; only the last, optional step uses it),
# REFINE (local|global|none: --refine override), DEVICE (gpu|auto, default gpu),
# BUDGET, T_TESTS (240), T_BENCH (120), T_PAPER (150), BUILD_ROOT (see below).
set -uo pipefail
cd "$(dirname "$0")/.."
T0=$SECONDS
OUT=${OUT:-./gpu-check-out}
mkdir -p "$OUT"
S=$OUT/summary.txt
BUDGET=${BUDGET:-480}
rm -f "$OUT"/{summary.txt,adapters.txt,tests.txt,bench.log,bench-default.json,bench-paper.json,bench-default-cpu.json}
: >"$S"
log() { echo "$*" | tee -a "$S"; }

# step NAME LIMIT_S OUTFILE CMD... : run CMD under timeout (capped by what is left of
# BUDGET): a .json OUTFILE gets stdout alone (stderr to bench.log); any other is appended
# with stdout + stderr. Records rc and wall time in summary.txt.
step() {
    local name=$1 lim=$2 out=$3; shift 3
    local left=$((BUDGET - (SECONDS - T0)))
    ((lim > left)) && lim=$left
    if ((lim < 10)); then
        printf '%-22s rc=skip  (%ss of the budget left)\n' "$name" "$left" | tee -a "$S"
        return 0
    fi
    echo "== $name (timeout ${lim}s): $*" >&2
    local t=$SECONDS rc
    if [[ $out != *.json ]]; then
        { echo "\$ $*"; timeout -k 5 "$lim" "$@" 2>&1; echo "exit $?"; } | tee -a "$out" >&2
        rc=$(tail -1 "$out" | sed -n 's/^exit //p')
    else
        echo "\$ $*" >>"$OUT/bench.log"
        timeout -k 5 "$lim" "$@" >"$out" 2>>"$OUT/bench.log"
        rc=$?
    fi
    ((rc == 124 || rc == 137)) && rc="$rc(timeout)"
    printf '%-22s rc=%-5s %4ss  -> %s\n' "$name" "${rc:-?}" "$((SECONDS - t))" "$out" | tee -a "$S"
}

# 1. loaders, driver files, GPU
{
    echo "# gpu-check $(date -u +%FT%TZ) on $(uname -nm)"
    if ! ldconfig -p | grep -q libvulkan; then
        if compgen -G '.gl/*.deb' >/dev/null; then
            for f in .gl/*.deb; do dpkg -x "$f" /; done
            ldconfig
            echo "loader: unpacked $(ls .gl/*.deb | wc -l) .gl/*.deb into /"
        else
            echo "loader: no libvulkan and no .gl/*.deb carried (Vulkan will be missing)"
        fi
    fi
    ldconfig -p | grep -q libvulkan && echo "loader: $(ldconfig -p | grep -m1 libvulkan.so.1)"
    icds=$(ls /usr/share/vulkan/icd.d/*.json /etc/vulkan/icd.d/*.json /usr/local/share/vulkan/icd.d/*.json 2>/dev/null)
    echo "ICDs: ${icds//$'\n'/ }"
    nv=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
    if [[ -z ${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-} ]] && ! grep -qi nvidia <<<"$icds" && [[ -f $nv ]]; then
        echo "VK_DRIVER_FILES=$nv"
    fi
    command -v nvidia-smi >/dev/null && nvidia-smi -L
} >"$OUT/adapters.txt" 2>&1
if v=$(sed -n 's/^VK_DRIVER_FILES=//p' "$OUT/adapters.txt") && [[ -n $v ]]; then
    export VK_DRIVER_FILES=$v
    egl=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
    [[ -f $egl ]] && export __EGL_VENDOR_LIBRARY_FILENAMES=$egl && echo "__EGL_VENDOR_LIBRARY_FILENAMES=$egl" >>"$OUT/adapters.txt"
fi
cat "$OUT/adapters.txt" >&2
head -1 "$OUT/adapters.txt" >>"$S"
grep -E '^(loader|VK_|GPU )' "$OUT/adapters.txt" >>"$S"

# 2. prebuilt binaries
BIN=${BIN:-target/release/partialbigrasp}
TEST_BIN=${TEST_BIN:-$(find target/release/deps -maxdepth 1 -type f -name 'engine-*' ! -name '*.d' -executable \
    -printf '%T@ %p\n' 2>/dev/null | sort -rn | head -1 | cut -d' ' -f2-)}
for b in "$BIN" "$TEST_BIN"; do
    if [[ -z $b || ! -x $b ]]; then
        log "FAIL: missing prebuilt binary '${b:-target/release/deps/engine-*}': build it where the repo builds" \
            "(cargo build --release; cargo test --release --test engine --no-run) and carry it (tools/README-gpu-check.md)"
        exit 2
    fi
done
log "bin: $BIN ($(stat -c %y "$BIN" | cut -d. -f1)); tests: $TEST_BIN ($(stat -c %y "$TEST_BIN" | cut -d. -f1))"
# The tests reach assets/demo, src/ and the CLI through the build's absolute CARGO_MANIFEST_DIR
# and CARGO_BIN_EXE_partialbigrasp: if the repo sits elsewhere here, link that path to this checkout.
BUILD_ROOT=${BUILD_ROOT:-/work/main}
if [[ ! -e $BUILD_ROOT/assets/demo ]] && grep -qaF "$BUILD_ROOT" "$TEST_BIN"; then
    mkdir -p "$(dirname "$BUILD_ROOT")" && ln -sfn "$PWD" "$BUILD_ROOT" && log "linked $BUILD_ROOT -> $PWD"
fi

# 3. adapters: every one wgpu sees (all backends), then the one the checks below choose
step info-all 60 "$OUT/adapters.txt" env -u WGPU_BACKEND -u WGPU_ADAPTER_NAME "$BIN" info
export WGPU_BACKEND=${WGPU_BACKEND:-vulkan}
[[ -n ${GPU_NAME:-} ]] && export WGPU_ADAPTER_NAME=$GPU_NAME
step info-chosen 60 "$OUT/adapters.txt" "$BIN" info
last_info=$(awk '/^\$ /{b=""} {b=b $0 "\n"} END{printf "%s", b}' "$OUT/adapters.txt")
log "$(grep -m1 '^chosen:' <<<"$last_info" || echo 'chosen: ?') [WGPU_BACKEND=$WGPU_BACKEND WGPU_ADAPTER_NAME=${WGPU_ADAPTER_NAME:-}]"
grep -q 'is a CPU driver' <<<"$last_info" && log "WARNING: the chosen adapter is a CPU driver, not the GPU"

# 4. the engine tests (GPU-vs-CPU parity etc.) on that adapter
step tests "${T_TESTS:-240}" "$OUT/tests.txt" "$TEST_BIN" --test-threads="${TEST_THREADS:-4}" ${TEST_FILTER:-}
log "tests: $(grep -E '^test result:' "$OUT/tests.txt" | tail -1)"
grep -E '^test .* FAILED$' "$OUT/tests.txt" | head -20 | tee -a "$S" >/dev/null

# 5. bench: shipped config (no CPU ratio), paper config on random weights (no CPU ratio),
# then the shipped config with the CPU-path ratio in whatever time is left.
B=(bench --json --device "${DEVICE:-gpu}" --scenes "${SCENES:-3}" --warmup "${WARMUP:-1}")
[[ -n ${REFINE:-} ]] && B+=(--refine "$REFINE")
summ() { # one line per bench JSON
    [[ -s $1 ]] && command -v python3 >/dev/null && python3 - "$1" <<'EOF' | tee -a "$S"
import json, sys
try:
    d = json.load(open(sys.argv[1])); l = d["latency_s"]; c = d.get("cpu_reference")
    print(f"  {d['config']} on {d['device']}: p50 {l['p50']:.3f}s p95 {l['p95']:.3f}s, {d['scenes_per_s']:.2f} scenes/s, "
          f"{d['mppi_samples_per_s']:.0f} MPPI samples/s" + (f", CPU path {c['mean_s']:.2f}s = {c['cpu_over_device']:.1f}x" if c else ""))
except Exception as e:
    print(f"  {sys.argv[1]}: not summarised ({e!r})")
EOF
}
step bench-default "${T_BENCH:-120}" "$OUT/bench-default.json" "$BIN" "${B[@]}" --cpu-scenes 0 --weights weights/default
summ "$OUT/bench-default.json"
PW=$(mktemp -d /tmp/paper-weights.XXXXXX)
step random-weights 60 "$OUT/bench.log" "$BIN" random-weights --config paper --seed 0 --out "$PW"
step bench-paper "${T_PAPER:-150}" "$OUT/bench-paper.json" "$BIN" "${B[@]}" --cpu-scenes 0 --weights "$PW"
summ "$OUT/bench-paper.json"
rm -rf "$PW"
step bench-default-cpu 9999 "$OUT/bench-default-cpu.json" "$BIN" "${B[@]}" --cpu-scenes "${CPU_SCENES:-1}" --weights weights/default
summ "$OUT/bench-default-cpu.json"
log "total $((SECONDS - T0))s"
