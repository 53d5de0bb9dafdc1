#!/usr/bin/env bash
# The main job: sets up everything, runs the whole pipeline headless on the built-in simulated
# Livox Avia for a fixed time, and prints what it found.
#   scripts/run_pipeline.sh [SECONDS] [extra pipeline.launch args, e.g. scene:=city_center]
set -euo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
WS=${LIVOX_WS:-$ROOT/.ws}
SECONDS_TO_RUN=${1:-30}
shift || true

source "$ROOT/scripts/private_master.sh"
livox_private_master
# pipeline.launch puts everything under its ns argument; the monitor must look there too.
NS=livox_surveillance
for a in "$@"; do
  case "$a" in ns:=*) NS=${a#ns:=} ;; esac
done
LOG=$WS/pipeline.log
roslaunch -p "$PORT" livox_surveillance pipeline.launch gui:=false "$@" >"$LOG" 2>&1 &
LAUNCH_PID=$!
trap 'kill -INT $LAUNCH_PID 2>/dev/null; wait $LAUNCH_PID 2>/dev/null || true' EXIT
# The monitor starts once the master answers (it also waits itself, quietly).
livox_wait_for_master $LAUNCH_PID || true
echo "run_pipeline: pipeline.launch started (log: $LOG); watching for $SECONDS_TO_RUN s"
status=0
rosrun livox_surveillance pipeline_monitor __ns:="/$NS" _duration:="$SECONDS_TO_RUN" || status=$?
if [ $status -ne 0 ]; then
  echo "run_pipeline: the pipeline produced nothing; the end of $LOG:" >&2
  tail -30 "$LOG" >&2
fi
exit $status
