#!/usr/bin/env bash
# The main job: one scenario end to end on the ROS 2 graph.
#
#   scripts/demo.sh [SCENARIO] [METHOD]        (defaults: s1_n3 eaw)
#
# Sets up the workspace if needed, then starts planner_node, sim_node, one guidance_node per
# USV (namespace usv_<i>) and recorder_node as separate processes from their entry points, on
# a ROS domain of their own with localhost-only discovery; waits for the run to end; stops
# every child (Ctrl-C or the failure of any node stops them all; none is left behind); prints
# the bag path, the run's metrics (usv-analyze) and its figures, written into the bag's folder
# (figures/<scenario>/, the time-lapse among them). Exits non-zero when any node failed.
# Environment: USV_TRIAL, USV_SEED (a robustness trial), USV_FAMILY=1 (the trial draws from the
# erratic family), USV_GUARD=1 (the safety guard on), USV_COLREGS=1 (the rule-aware mode on),
# USV_BAG (bag folder to create),
# USV_LOG_DIR (node logs), USV_FIGURES=0 (no figures after the run), USV_LOCKSTEP=false +
# USV_RTF (paced mode), USV_RESPAWN=1 (restart a guidance node that dies, as launch's respawn
# would), USV_LIVE=1 (serve the graph
# live to Foxglove/Lichtblick with bridge_node on ws://127.0.0.1:${USV_LIVE_PORT:-8765}; the
# run is then paced, USV_RTF default 2, unless USV_LOCKSTEP=true), USV_ON_MISSING=pause (lockstep
# waits for a guidance node that stopped answering instead of failsafing its USV), USV_PARAMS=FILE
# (a parameter file, e.g. usv-tune's params.yaml, over the scenario's guidance parameters),
# USV_MAX_RTF (lockstep at most this many times real time; default: as fast as the nodes answer).
set -uo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
SCENARIO=${1:-s1_n3}
METHOD=${2:-eaw}
bash scripts/setup.sh || exit $?
set +u; source scripts/env.sh; set -u
source scripts/domain.sh

stamp=$(date +%Y%m%d-%H%M%S)-$$
name=$(basename "$SCENARIO" .yaml)
BAG=${USV_BAG:-bags/$name-$METHOD-$stamp}
LOG_DIR=${USV_LOG_DIR:-log/demo/$name-$METHOD-$stamp}
PARAMS="$LOG_DIR/params"
mkdir -p "$LOG_DIR"
ids=$(usv-params "$SCENARIO" --out "$PARAMS" --method "$METHOD" --trial "${USV_TRIAL:-0}" \
      ${USV_SEED:+--seed "$USV_SEED"} ${USV_FAMILY:+--family} ${USV_GUARD:+--guard} ${USV_COLREGS:+--colregs} \
      ${USV_PARAMS:+--params "$USV_PARAMS"}) || exit 2

pids=()
names=()
nap() {  # nap SECONDS: sleep where a Ctrl-C runs the trap at once
  # bash takes a SIGINT that comes while a foreground command runs as that command's to handle
  # when the command does not die of it (bash manual, "Signals"); the `wait` builtin instead is
  # interrupted by a trapped signal and runs the trap at once. (A fresh-clone CI run saw a
  # Ctrl-C'd demo exit 1, the nodes' deaths seen by the loop below, instead of 130.)
  sleep "$1" &
  wait $! 2>/dev/null
}
wait_gone() {  # wait_gone SECONDS PID...: true once every PID has exited, false at the deadline
  # A deadline on the clock (EPOCHREALTIME, no fork), not a count of polls: on a loaded machine
  # each `sleep 0.1` takes longer, and 50 polls were 10 s instead of 5.
  local until=$(( ${EPOCHREALTIME/./} + $1 * 1000000 )) p left; shift
  while :; do
    left=0
    for p in "$@"; do kill -0 "$p" 2>/dev/null && { left=1; break; }; done
    [ $left = 0 ] && return 0
    [ "${EPOCHREALTIME/./}" -lt "$until" ] || return 1
    nap 0.1
  done
}
RECORDER_CLOSE_S=10  # the recorder's time to finish the bag after SIGINT before SIGKILL
cleanup() {  # SIGINT to every node still running, SIGTERM after 5 s, SIGKILL 1 s later
  # (the recorder, which ignores further signals once it finishes the bag, is given
  # RECORDER_CLOSE_S from the SIGINT: a fresh-clone CI run on a loaded machine saw it still
  # writing the bag's metadata 5 s after the SIGINT, and the SIGTERM then cut it short)
  trap - INT TERM EXIT
  local alive=() others=() p
  for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive+=("$p"); done
  [ ${#alive[@]} -eq 0 ] && return
  for p in "${alive[@]}"; do [ "$p" = "${recorder_pid:-}" ] || others+=("$p"); done
  kill -INT "${alive[@]}" 2>/dev/null
  if ! wait_gone 5 "${alive[@]}"; then
    for p in "${others[@]}"; do kill -0 "$p" 2>/dev/null && kill -TERM "$p" 2>/dev/null; done
    if [ ${#others[@]} -gt 0 ] && ! wait_gone 1 "${others[@]}"; then
      for p in "${others[@]}"; do kill -0 "$p" 2>/dev/null && kill -KILL "$p" 2>/dev/null; done
    fi
    if [ -n "${recorder_pid:-}" ] && ! wait_gone $((RECORDER_CLOSE_S - 6)) "$recorder_pid"; then
      kill -KILL "$recorder_pid" 2>/dev/null
    fi
  fi
  wait 2>/dev/null
}
interrupted() { echo "demo: interrupted; stopping every node" >&2; cleanup; exit 130; }
trap interrupted INT TERM
trap cleanup EXIT

start() {  # start NAME LOGFILE COMMAND...
  local n=$1 log=$2; shift 2
  "$@" >"$log" 2>&1 &
  pids+=($!)
  names+=("$n")
}

echo "demo: $name / $METHOD on ROS_DOMAIN_ID=$ROS_DOMAIN_ID; logs in $LOG_DIR" >&2
start recorder "$LOG_DIR/recorder.log" recorder_node --ros-args -p output:="$BAG" \
  -p use_sim_time:=true
start planner "$LOG_DIR/planner.log" planner_node --ros-args --params-file "$PARAMS/planner.yaml"
GUIDANCE_CMD=(guidance_node --ros-args)
for i in $ids; do
  start "guidance_$i" "$LOG_DIR/guidance_$i.log" "${GUIDANCE_CMD[@]}" -r __ns:=/usv_$i \
    --params-file "$PARAMS/guidance_$i.yaml"
done
if [ "${USV_LIVE:-0}" = 1 ]; then
  live_port=${USV_LIVE_PORT:-8765}
  start bridge "$LOG_DIR/bridge.log" bridge_node --ros-args -p port:="$live_port"
  for _ in $(seq 100); do grep -q 'serving the graph live' "$LOG_DIR/bridge.log" && break
    kill -0 "${pids[-1]}" 2>/dev/null || break; nap 0.1; done
  if ! grep -q 'serving the graph live' "$LOG_DIR/bridge.log"; then
    echo "demo: FAILED: bridge_node did not start; see $LOG_DIR/bridge.log" >&2
    tail -n 5 "$LOG_DIR/bridge.log" >&2
    exit 1
  fi
  echo "demo: live at ws://127.0.0.1:$live_port: in Lichtblick or Foxglove, Open connection ->" \
    "Foxglove WebSocket -> ws://127.0.0.1:$live_port, then import the layout" \
    "src/usv_sim/usv_sim/foxglove/usv_layout.json"
  USV_LOCKSTEP=${USV_LOCKSTEP:-false}
  USV_RTF=${USV_RTF:-2.0}
fi
rtf=${USV_RTF:-1.0}
[[ $rtf == *.* || $rtf == *e* ]] || rtf="$rtf.0"  # a double parameter: "10" would be refused
max_rtf=${USV_MAX_RTF:-0.0}
[[ $max_rtf == *.* || $max_rtf == *e* ]] || max_rtf="$max_rtf.0"
start sim "$LOG_DIR/sim.log" sim_node --ros-args --params-file "$PARAMS/sim.yaml" \
  -p wait_for_recorder:=true -p lockstep:="${USV_LOCKSTEP:-true}" -p real_time_factor:="$rtf" \
  -p on_missing_node:="${USV_ON_MISSING:-failsafe}" -p max_real_time_factor:="$max_rtf"
sim_pid=${pids[-1]}
recorder_pid=${pids[0]}

# Wait for the simulator to finish. The planner or the recorder dying first aborts the run;
# a guidance node dying does not (the simulator gives its USV the failsafe command and the
# others go on), but makes the exit status non-zero unless USV_RESPAWN=1 restarts it.
failed=""
died=""
restarts=0
t0=$(date +%s.%N)
while kill -0 "$sim_pid" 2>/dev/null; do
  for k in "${!pids[@]}"; do
    p=${pids[$k]}
    [ "$p" = "$sim_pid" ] && continue
    kill -0 "$p" 2>/dev/null && continue
    wait "$p"; rc=$?
    n=${names[$k]}
    case "$n" in
      recorder) [ $rc = 0 ] && continue; failed="recorder (exit $rc)"; break 2;;
      bridge) failed="bridge (exit $rc)"; break 2;;
      planner) failed="planner (exit $rc)"; break 2;;
      guidance_*)
        i=${n#guidance_}
        echo "demo: $n died (exit $rc)" >&2
        if [ "${USV_RESPAWN:-0}" = 1 ]; then
          restarts=$((restarts + 1))
          "${GUIDANCE_CMD[@]}" -r __ns:=/usv_$i --params-file "$PARAMS/guidance_$i.yaml" \
            >>"$LOG_DIR/$n.log" 2>&1 &
          pids[$k]=$!
          echo "demo: $n restarted (pid ${pids[$k]})" >&2
        else
          died="$died $n(exit $rc)"
          pids[$k]=$sim_pid  # stop watching it
        fi;;
    esac
  done
  nap 0.2
done
if [ -z "$failed" ]; then
  wait "$sim_pid"; rc=$?
  [ $rc = 0 ] || failed="sim (exit $rc)"
fi
wall=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN {printf "%.1f", b - a}')
# Nodes dead before the simulator, or the simulator failing: when that was a Ctrl-C (the
# process group gets it, and a node starting dies of it at once), give its trap the moment to
# run before this counts as a failure (a fresh-clone run saw exit 1 instead of 130 so).
[ -z "$failed$died" ] || nap 0.5
# The recorder finishes the bag by itself once the run is done.
wait_gone 15 "$recorder_pid" || true
cleanup
if [ -n "$failed" ]; then
  echo "demo: FAILED: $failed; see $LOG_DIR" >&2
  tail -n 5 "$LOG_DIR"/*.log >&2
  exit 1
fi
echo "demo: run finished in ${wall} s wall; bag: $BAG"
# The run's figures go into the bag's folder (rosbag2 readers ignore them), so they travel with it.
echo "demo: bag:       $BAG/$(basename "$BAG").mcap"
if [ "${USV_FIGURES:-1}" != 0 ]; then
  alog="$LOG_DIR/analyze.log"
  usv-analyze "$BAG" --plots "$BAG/figures" 2>"$alog" || { cat "$alog" >&2; exit 2; }
  grep -v '^usv-analyze: figure ' "$alog" >&2
  timelapse=$(sed -n 's/^usv-analyze: figure \(.*timelapse\.png\)$/\1/p' "$alog" | head -n 1)
  echo "demo: figures:   $(dirname "${timelapse:-$BAG/figures/x}")/ (time-lapse: ${timelapse:-none})"
else
  echo "demo: figures:   not made (USV_FIGURES=0)"
fi
echo "demo: replay:    open the .mcap in Foxglove or Lichtblick and import the layout" \
  "src/usv_sim/usv_sim/foxglove/usv_layout.json (with navigation noise: usv_sea_layout.json)"
if [ -n "$died" ]; then
  echo "demo: the run completed, but guidance node(s) died:$died (failsafe applied)" >&2
  exit 1
fi
[ $restarts = 0 ] || echo "demo: $restarts guidance restart(s); the run completed" >&2
