#!/usr/bin/env bash
# Sets up everything (Debian packages, workspace, Release build with tests), runs every gtest
# and rostest of livox_surveillance, and ends with the line "N passed, N failed".
set -uo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
WS=${LIVOX_WS:-$ROOT/.ws}

bash "$ROOT/scripts/setup.sh" --tests || { echo "0 passed, 1 failed"; exit 1; }

set +u
source "$WS/devel/setup.bash"
set -u
cd "$WS"
rm -rf "$WS/build/test_results"
# One test at a time: rostests start their own master and time-sensitive nodes, and the
# machine may have only two cores.
echo "run_tests: running gtests and rostests (log: $WS/test.log)"
catkin_make run_tests -j1 >"$WS/test.log" 2>&1
grep -E "^\[ *(RUN|  OK|  FAILED) *\]|SUMMARY|^ \* RESULT|Testing result" "$WS/test.log" | grep -v "^\[ RUN" | tail -n 400 || true
/usr/bin/python3 "$ROOT/scripts/count_results.py" "$WS/build/test_results"
