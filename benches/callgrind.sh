#!/usr/bin/env bash
# Instructions per vehicle-step from valgrind's callgrind: repeatable where wall-clock is not.
# Counts only the measured loop (`--toggle-collect=*measured_steps*`; warm-up and set-up are
# separate functions), single-threaded, and divides by N × measured steps.
#
#   bash benches/callgrind.sh [N] [STEPS]      (defaults: 256 cars, 100 measured steps)
# Expects target/release/wallwheel-bench (built with --features rapier for the Rapier rows)
# and, optionally, target/release/bullet-harness; benches/run.sh builds both and calls this.
# Writes benches/results/callgrind.csv.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-256}
STEPS=${2:-100}
BIN=target/release/wallwheel-bench
HARNESS=target/release/bullet-harness
OUT=benches/results/callgrind.csv
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
command -v valgrind >/dev/null || { echo "callgrind: valgrind not installed (apt-get install -y valgrind): skipped"; exit 0; }

count() { # name, command...: prints the instructions collected in the measured loop
    local name=$1; shift
    valgrind --tool=callgrind --toggle-collect='*measured_steps*' \
        --callgrind-out-file="$TMP/$name.out" "$@" >/dev/null 2>"$TMP/$name.err"
    awk '/^totals:/ {print $2}' "$TMP/$name.out"
}

{
    echo "# instructions per vehicle-step (callgrind Ir), N=$N, $STEPS measured steps after 60 warm-up, 1 thread"
    echo "# machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), $(date -u +%Y-%m-%d)"
    echo "engine,model,scene,n,steps,instructions,instructions_per_vehicle_step"
} >"$OUT"
row() { # engine model scene instructions
    echo "$1,$2,$3,$N,$STEPS,$4,$(( $4 / (N * STEPS) ))" | tee -a "$OUT"
}
for scene in heightfield flat; do
    for model in default paper pacejka angular-velocity front-wheel; do
        ir=$(count "ww-$model-$scene" $BIN --engines wallwheel --models $model --scenes $scene \
            --n $N --threads 1 --budget $((N * STEPS)))
        row wallwheel $model $scene "$ir"
    done
    if $BIN --engines rapier --scenes flat --n 1 --budget 20 2>&1 | grep -q "rapier: skipped"; then
        echo "rapier: skipped (wallwheel-bench built without --features rapier)"
    else
        ir=$(count "rapier-$scene" $BIN --engines rapier --scenes $scene --n $N --budget $((N * STEPS)))
        row rapier DynamicRayCastVehicle $scene "$ir"
    fi
    if [ -x $HARNESS ]; then
        ir=$(count "bullet-$scene" $HARNESS $scene $N $STEPS)
        row bullet btRaycastVehicle $scene "$ir"
    else
        echo "bullet: skipped (no $HARNESS; benches/run.sh builds it when libbullet-dev is installed)"
    fi
done
echo "wrote $OUT"
