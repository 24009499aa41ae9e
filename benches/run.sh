#!/usr/bin/env bash
# The peer comparison of issue 5, one command:
#
#   bash benches/run.sh            # wall-clock, callgrind and wasm; writes benches/results/*.csv
#   bash benches/run.sh --quick    # N up to 256 only, no callgrind (a smoke run, ~1 min)
#
# Builds wallwheel-bench with Rapier (release), the Bullet harness when Debian's libbullet-dev is
# installed (skipped with a message when not), and the wasm scene when the wasm32 target and
# node are there. Wall-clock is noisy on a shared machine: the figures to quote are callgrind's.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_BUILD_JOBS=${CARGO_BUILD_JOBS:-1}
QUICK=${1:-}
RES=benches/results
mkdir -p $RES
MACHINE="$(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), $(date -u +%Y-%m-%d)"
echo "machine: $MACHINE"

cargo build --release -p wallwheel-bench --features rapier
BIN=target/release/wallwheel-bench
BULLET=()
if [ -f /usr/include/bullet/btBulletDynamicsCommon.h ]; then
    g++ -O2 -I/usr/include/bullet crates/wallwheel-bench/bullet/harness.cpp \
        -lBulletDynamics -lBulletCollision -lLinearMath -o target/release/bullet-harness
    BULLET=(--bullet target/release/bullet-harness)
else
    echo "bullet: libbullet-dev not installed (apt-get install -y libbullet-dev): Bullet skipped"
fi

with_machine() { # file: prepend the machine line to a CSV the binary wrote
    { echo "# machine: $MACHINE"; cat "$1"; } >"$1.tmp" && mv "$1.tmp" "$1"
}

if [ "$QUICK" = "--quick" ]; then
    $BIN --engines wallwheel,rapier,bullet "${BULLET[@]}" --n 1,16,256 --budget 200000
    exit 0
fi

# 1. Every engine and wallwheel model, N = 1, 16, 256 (600 steps), 4096 (budget-capped).
$BIN --engines wallwheel,rapier,bullet "${BULLET[@]}" \
    --models default,paper,pacejka,angular-velocity,front-wheel \
    --n 1,16,256,4096 --budget 1000000 --csv $RES/peers.csv
with_machine $RES/peers.csv
# 2. Scaling of the batched API: default model, N up to 65536, 1 and 2 threads. The step count
#    is cut so that N × steps ≤ 8e6 (recorded in the CSV).
$BIN --engines wallwheel --models default --n 1,16,256,4096,65536 --threads 1,2 \
    --budget 8000000 --csv $RES/scaling.csv
with_machine $RES/scaling.csv
# 3. Instructions per vehicle-step.
bash benches/callgrind.sh 256 100
# 4. wasm in node against the same serial step natively.
if rustup target list --installed 2>/dev/null | grep -q wasm32-unknown-unknown && command -v node >/dev/null; then
    cargo build --release -p wallwheel-bench --example wasm_scene --target wasm32-unknown-unknown
    WASM=target/wasm32-unknown-unknown/release/examples/wasm_scene.wasm
    {
        echo "# machine: $MACHINE; node $(node --version)"
        echo "scene,n,steps,native_vehicle_steps_per_s,wasm_vehicle_steps_per_s,wasm_over_native_time,native_hash,wasm_hash"
    } >$RES/wasm.csv
    for scene in heightfield flat; do
        native=$($BIN --engines wallwheel-serial --scenes $scene --n 256 --budget 153600)
        nrate=$(echo "$native" | awk '/vehicle-steps/ {for (i = 1; i <= NF; i++) if ($(i+1) == "vehicle-steps/s") print $i}')
        nhash=$(echo "$native" | awk '/state hash/ {print $3}')
        read -r _ _ _ steps _ wrate whash < <(node benches/wasm/run.mjs $WASM $scene 256 600)
        ratio=$(awk -v a="$nrate" -v b="$wrate" 'BEGIN {printf "%.2f", a / b}')
        echo "$scene,256,$steps,$nrate,$wrate,$ratio,$nhash,$whash" | tee -a $RES/wasm.csv
        [ "$nhash" = "$whash" ] || echo "WARNING: wasm and native states differ ($scene)"
    done
else
    echo "wasm: needs 'rustup target add wasm32-unknown-unknown' and node: skipped"
fi
echo "results in $RES/"
