#!/usr/bin/env bash
# The long fuzz run (docs/fuzzing.md): every target, or the one named, for ITERS executions
# (default 1e6) from SEED (default 1). Exit status 1 if any input panicked; an allocation over
# the cap aborts the run and names the iteration to replay.
#   scripts/fuzz.sh [target|all]      targets: mcap metadata cdr ros_args params urdf discovery_csv
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release --example fuzz -- --target "${1:-all}" --iters "${ITERS:-1000000}" --seed "${SEED:-1}"
