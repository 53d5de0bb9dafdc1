#!/usr/bin/env bash
# Soak and load: runs pipeline.launch on a private master (a free port) with the simulated Avia
# sped up RATE times (default 10: 2.4 M points/s, 100 frames/s) for MINUTES (default 10), and
# prints frames in / out per stage, frames dropped (each stage's own counters and the sequence
# gaps a subscriber sees), the nodelet manager's CPU and resident memory at start, after the
# warm-up (a fifth of the run, at least 30 s) and at the end. The last line is exactly:
#   soak: N frames in, N frames out, N lost, memory growth X %
#   scripts/soak.sh [MINUTES] [RATE] [REPLAY]   e.g. scripts/soak.sh 10 1   (real time, 240 k points/s)
# REPLAY (s, default 10 above 1x, else 0): the simulator casts only the first REPLAY seconds and
# replays them in a loop with stamps moving on (~replay_period), so that the source is not what
# limits the rate: ray casting 10x an Avia takes about one core by itself.
set -euo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
WS=${LIVOX_WS:-$ROOT/.ws}
MINUTES=${1:-10}
RATE=${2:-10}
REPLAY=${3:-$(/usr/bin/python3 -c "print(10 if float('$RATE') > 1 else 0)" 2>/dev/null || echo 0)}
/usr/bin/python3 -c "import sys; m=float('$MINUTES'); r=float('$RATE'); p=float('$REPLAY'); sys.exit(0 if 0 < m <= 10080 and 0.01 <= r <= 100 and (p == 0 or 0.1 <= p <= 120) else 1)" 2>/dev/null || {
  echo "usage: soak.sh [MINUTES (0-10080)] [RATE (0.01-100, times an Avia's point rate)] [REPLAY (0, or 0.1-120 s replayed in a loop)]" >&2; exit 2; }

source "$ROOT/scripts/private_master.sh"
livox_private_master
NS=soak
RUN=$(mktemp -d "${TMPDIR:-/tmp}/livox_soak.XXXXXX")
LOG=$RUN/pipeline.log
# A model file of its own, autosaved every 60 s as in a deployment.
roslaunch -p "$PORT" livox_surveillance pipeline.launch gui:=false ns:=$NS speed:="$RATE" replay_period:="$REPLAY" \
  model_path:="$RUN/model.bin" >"$LOG" 2>&1 &
LAUNCH_PID=$!
cleanup() {
  kill -INT $LAUNCH_PID 2>/dev/null || true
  wait $LAUNCH_PID 2>/dev/null || true
  rm -rf "$RUN"
}
trap cleanup EXIT
SECS=$(/usr/bin/python3 -c "print(float('$MINUTES') * 60)")
WARMUP=$(/usr/bin/python3 -c "print(max(30.0, float('$SECS') / 5))")
echo "soak.sh: pipeline.launch speed:=$RATE replay_period:=$REPLAY on port $PORT (log: $LOG, removed at the end)"
status=0
/usr/bin/python3 "$ROOT/scripts/soak_monitor.py" "/$NS" "/$NS/livox_manager" "$SECS" "$WARMUP" "$RATE" || status=$?
if [ $status -ne 0 ]; then
  echo "soak.sh: the end of $LOG:" >&2
  tail -30 "$LOG" >&2
fi
exit $status
