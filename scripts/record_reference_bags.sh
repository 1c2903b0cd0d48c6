#!/usr/bin/env bash
# Regenerate the reference bags in bags/: the planar 3-DOF stage (paper 000) tracking a 50 µm
# circle at 8 µm/s, open, semi-closed and closed loop, recorded THROUGH the node suite: the planar
# node set (stage_sim, ppca_driver, sensor_fusion, kinematics, controller) as separate
# processes, the trajectory node running the circle program, and the recorder node writing the
# bag over DDS (loopback, a private domain). Usage: scripts/record_reference_bags.sh [out_dir]
# MODES="open_loop semi_closed closed" (the default) chooses the loops; RUN_S the wall time of
# each. Open loop is the semi-closed controller (no probe feedback) with the PPCA driver's SGS
# servo off (servo:=false): the set-points drive the stacks on the datasheet scale.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${1:-bags}"
TARGET="${CARGO_TARGET_DIR:-target}"
cargo build --release -q -p flexstage-nodes --bin stage_sim --bin ppca_driver --bin sensor_fusion \
  --bin kinematics --bin controller --bin trajectory --bin recorder
BIN="$TARGET/release"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$((100 + $$ % 100))}"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
PARAMS=params/planar_3dof.yaml
URDF=urdf/planar_3dof.urdf
SEED=1   # stage_sim's seed in $PARAMS (recorded as provenance)
# Paper 000's sequence: 1 s approach from home, 6 s dwell, one revolution of the 50 µm circle
# at 8 µm/s (π·50/8 = 19.6 s), 6 s dwell: 32.6 s (the homing windows are the dwells' last 5 s).
RUN_S="${RUN_S:-60}"   # wall seconds: lockstep on 2 cores runs below real time
# The topics the circle metrics need (set-point, fused pose), the joint states (124 Hz) and
# diagnostics. actuator_state (1.24 kHz of noisy SGS readings) would triple the size, so the
# 1st-DLM variation is not in these bags; zstd level 19 keeps the two at a few MB.
REGEX='/(setpoint|pose|joint_states|diagnostics)$'
PIDS=()
cleanup() { for p in "${PIDS[@]}"; do kill -INT "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT
ros() { echo --stage planar_3dof --ros-args -r __ns:=/planar_3dof --params-file "$PARAMS"; }
# Simulated time: stage_sim owns /clock and the loop runs in lockstep (nodes/src/lockstep.rs),
# so every header stamp is on one clock and no step is lost to machine load.
SIM="-p use_sim_time:=true"

for MODE in ${MODES:-open_loop semi_closed closed}; do
  BAG="$OUT/planar_circle_8um_s_${MODE}"
  rm -rf "$BAG"
  PIDS=()
  "$BIN/stage_sim" $(ros) -p publish_clock:=true >/dev/null & PIDS+=($!)
  SERVO=true; CTRL=$MODE
  if [ "$MODE" = open_loop ]; then SERVO=false; CTRL=semi_closed; fi
  "$BIN/ppca_driver" $(ros) $SIM -p servo:=$SERVO >/dev/null & PIDS+=($!)
  for ROLE in sensor_fusion kinematics; do
    "$BIN/$ROLE" $(ros) $SIM >/dev/null & PIDS+=($!)
  done
  "$BIN/controller" $(ros) $SIM -p mode:=$CTRL >/dev/null & PIDS+=($!)
  "$BIN/recorder" --ros-args -r __ns:=/planar_3dof -p "output:='$BAG'" -p "regex:='$REGEX'" \
    -p "urdf_file:='$URDF'" -p "params_file:='$PARAMS'" -p seed:=$SEED -p compression_level:=19 \
    -p "note:='planar_3dof circle 50 um at 8 um/s, $MODE loop, node suite (scripts/record_reference_bags.sh)'" &
  REC=$!
  sleep 3   # discovery, the stage settles at home
  "$BIN/trajectory" $(ros) $SIM -p enabled:=true -p program.kind:=circle -p program.diameter_m:=50.0e-6 \
    -p program.speed_m_per_s:=8.0e-6 -p program.approach_s:=1.0 -p program.dwell_s:=6.0 >/dev/null & PIDS+=($!)
  sleep "$RUN_S"
  kill -INT "$REC"
  wait "$REC"
  cleanup
  PIDS=()
  du -sh "$BAG"
done
