#!/usr/bin/env bash
# Sets up everything (Debian packages, workspace, Release build with tests), runs every gtest
# and rostest of livox_surveillance, and ends with the line "N passed, N failed".
#   scripts/run_tests.sh               the Release suite (what .ci/run runs)
#   scripts/run_tests.sh --sanitize    every gtest and rostest built with both sanitizers, in a
#                                      workspace of its own (.ws-asan), halting on the first report
#   LIVOX_SANITIZED_CORE=1             (normal mode) then also the core gtests built with
#                                      AddressSanitizer + UndefinedBehaviorSanitizer (.ws-asan)
set -uo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
MODE=normal
case "${1:-}" in
  "") ;;
  --sanitize) MODE=sanitize ;;
  *) echo "usage: run_tests.sh [--sanitize]" >&2; exit 2 ;;
esac
START=$(date +%s)

# The core gtests, by name (test/core/test_*.cpp): the part of the suite without ROS.
CORE_TESTS=()
for f in "$ROOT"/test/core/test_*.cpp; do CORE_TESTS+=("$(basename "$f" .cpp)"); done

# Sanitizer settings of every sanitized run. Halt on the first report (the build also passes
# -fno-sanitize-recover=all); a report fails its test. Suppressions are only for third-party
# libraries' known reports, each named in test/sanitizer/*.supp.
sanitizer_env() {
  local leaks=$1
  export ASAN_OPTIONS="halt_on_error=1:detect_leaks=$leaks:detect_odr_violation=0:suppressions=$ROOT/test/sanitizer/asan.supp"
  export LSAN_OPTIONS="suppressions=$ROOT/test/sanitizer/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$ROOT/test/sanitizer/ubsan.supp"
}

# Runs make targets of a workspace's run_tests_* family, one at a time, into its test_results.
run_targets() {
  local ws=$1 log=$2
  shift 2
  local t
  for t in "$@"; do
    make -C "$ws/build" -j1 "$t" >>"$log" 2>&1
  done
}

if [ "$MODE" = normal ]; then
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
  RESULTS=("$WS/build/test_results")
  if [ "${LIVOX_SANITIZED_CORE:-0}" = 1 ]; then
    # The core gtests again, built with ASan + UBSan (leak checking on): see README "Tests".
    AWS=$ROOT/.ws-asan
    [ -n "${LIVOX_WS:-}" ] && AWS=$LIVOX_WS-asan
    echo "run_tests: building the core gtests with AddressSanitizer + UndefinedBehaviorSanitizer ($AWS)"
    targets=()
    for t in "${CORE_TESTS[@]}"; do targets+=("livox_surveillance_$t"); done
    # Built outside the Release workspace's environment (sourced above), as on a fresh shell.
    if env -u CMAKE_PREFIX_PATH -u ROS_PACKAGE_PATH -u LD_LIBRARY_PATH -u PYTHONPATH -u PKG_CONFIG_PATH \
        LIVOX_WS="$AWS" LIVOX_BUILD_TARGETS="${targets[*]}" bash "$ROOT/scripts/setup.sh" --sanitize; then
      rm -rf "$AWS/build/test_results"
      sanitizer_env 1
      echo "run_tests: running the sanitized core gtests (log: $AWS/test.log)"
      : >"$AWS/test.log"
      runs=()
      for t in "${CORE_TESTS[@]}"; do runs+=("run_tests_livox_surveillance_gtest_$t"); done
      run_targets "$AWS" "$AWS/test.log" "${runs[@]}"
      unset ASAN_OPTIONS LSAN_OPTIONS UBSAN_OPTIONS
      grep -E "^\[  FAILED  \]|ERROR: AddressSanitizer|ERROR: LeakSanitizer|runtime error" "$AWS/test.log" | head -40 || true
      RESULTS+=("$AWS/build/test_results")
    else
      # Counted as one failure beside the Release results, not instead of them.
      mkdir -p "$AWS/build/test_results/livox_surveillance"
      printf '<testsuite name="sanitized_build" tests="1" failures="1"><testcase classname="run_tests" name="SanitizedCoreBuild"><failure message="the sanitized build of the core gtests failed: see %s/build.log"/></testcase></testsuite>\n' \
        "$AWS" >"$AWS/build/test_results/livox_surveillance/sanitized_build.xml"
      RESULTS+=("$AWS/build/test_results")
    fi
  fi
  echo "run_tests: $(( $(date +%s) - START )) s"
  /usr/bin/python3 "$ROOT/scripts/count_results.py" "${RESULTS[@]}"
  exit $?
fi

# --sanitize: the whole suite, sanitized.
WS=${LIVOX_WS:-$ROOT/.ws-asan}
LIVOX_WS=$WS bash "$ROOT/scripts/setup.sh" --tests --sanitize || { echo "0 passed, 1 failed"; exit 1; }
set +u
source "$WS/devel/setup.bash"
set -u
cd "$WS"
rm -rf "$WS/build/test_results"
: >"$WS/test.log"
echo "run_tests: running the sanitized gtests and rostests (log: $WS/test.log)"
# 1. The core gtests with leak checking: the binaries are instrumented, make is not.
sanitizer_env 1
runs=()
for t in "${CORE_TESTS[@]}"; do runs+=("run_tests_livox_surveillance_gtest_$t"); done
run_targets "$WS" "$WS/test.log" "${runs[@]}"
# 2. Everything that starts a process we did not build (the nodelet manager, rostest, roslaunch,
# python) with the ASan runtime preloaded, as a dlopen()ed instrumented plugin needs. Leak checking
# is off there: it would report the leaks of python and of the nodelet manager's own exit.
export LD_PRELOAD="$(gcc -print-file-name=libasan.so) $(gcc -print-file-name=libubsan.so)"
sanitizer_env 0
runs=()
for f in "$ROOT"/test/ros/test_*.cpp; do runs+=("run_tests_livox_surveillance_gtest_$(basename "$f" .cpp)"); done
runs+=(run_tests_livox_surveillance_rostest run_tests_livox_surveillance_roslaunch-check)
run_targets "$WS" "$WS/test.log" "${runs[@]}"
unset LD_PRELOAD ASAN_OPTIONS LSAN_OPTIONS UBSAN_OPTIONS
grep -E "^\[  FAILED  \]|ERROR: AddressSanitizer|ERROR: LeakSanitizer|runtime error|SUMMARY: " "$WS/test.log" | head -60 || true
echo "run_tests: $(( $(date +%s) - START )) s"
/usr/bin/python3 "$ROOT/scripts/count_results.py" "$WS/build/test_results"
