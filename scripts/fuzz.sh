#!/usr/bin/env bash
# Fuzzes every decoder of outside data with libFuzzer under AddressSanitizer and
# UndefinedBehaviorSanitizer:
#   bash scripts/fuzz.sh [SECONDS_PER_HARNESS]     (default 60)
#   LIVOX_FUZZ_HARNESSES="range_tiff params" bash scripts/fuzz.sh 600   (only these harnesses)
# Installs clang and libFuzzer (Debian packages) when missing, builds the normal workspace (for
# the generated messages) and the harnesses of test/fuzz/ in .ws/fuzz-build, runs each harness on
# a private copy of its seed corpus (test/fuzz/corpus/NAME/), and prints one line per harness:
#   NAME: N executions, N crashes (cov C, ft F, corpus K inputs)
# Exits non-zero on any crash or sanitizer report; the crashing input is kept in a private
# folder whose path is printed (copy it to test/fuzz/regressions/NAME/ once it is fixed).
set -uo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
export DEBIAN_FRONTEND=noninteractive
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
WS=${LIVOX_WS:-$ROOT/.ws}
PER=${1:-60}
case "$PER" in ''|*[!0-9]*) echo "usage: fuzz.sh [SECONDS_PER_HARNESS]" >&2; exit 2 ;; esac

FUZZ_PACKAGES=(clang libclang-rt-14-dev libfuzzer-14-dev)
missing=()
for p in "${FUZZ_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "fuzz: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO=sudo
  { $SUDO apt-get update -qq && $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"; } >/dev/null 2>&1 || {
    echo "fuzz: could not install ${missing[*]}" >&2; exit 1; }
fi

bash "$ROOT/scripts/setup.sh" || exit 1
BUILD=$WS/fuzz-build
cmake -S "$ROOT/test/fuzz" -B "$BUILD" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DLIVOX_ROOT="$ROOT" -DLIVOX_DEVEL="$WS/devel" >"$WS/fuzz-build.log" 2>&1 &&
  cmake --build "$BUILD" -j"$(nproc)" >>"$WS/fuzz-build.log" 2>&1 || {
  echo "fuzz: building the harnesses failed; the end of $WS/fuzz-build.log:" >&2
  grep -E "error" "$WS/fuzz-build.log" | head -20 >&2
  exit 1
}

OUT=$(mktemp -d "${TMPDIR:-/tmp}/livox_fuzz_run.XXXXXX")
failed=0
export ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:allocator_may_return_null=0
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
for h in ${LIVOX_FUZZ_HARNESSES:-pcd npy csv scene model cloud custom range_tiff correspondences camera_config params}; do
  corpus=$OUT/$h/corpus
  mkdir -p "$corpus" "$OUT/$h/crashes"
  cp "$ROOT/test/fuzz/corpus/$h/"* "$corpus/" 2>/dev/null
  [ -d "$ROOT/test/fuzz/regressions/$h" ] && cp "$ROOT/test/fuzz/regressions/$h/"* "$corpus/" 2>/dev/null
  [ "$h" = scene ] && cp "$ROOT"/scenes/*.yaml "$corpus/"
  # Allocations over 1 GiB count as findings: a size taken from the input reached malloc.
  # TMPDIR inside the run's folder: the harnesses' scratch files go where this script removes them,
  # also when a harness dies without running its destructors.
  TMPDIR="$OUT/$h" "$BUILD/fuzz_$h" -max_total_time="$PER" -timeout=10 -rss_limit_mb=3072 -malloc_limit_mb=1024 \
    -print_final_stats=1 -artifact_prefix="$OUT/$h/crashes/" "$corpus" >"$OUT/$h/log" 2>&1
  status=$?
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$OUT/$h/log" | awk '{print $2}' | tail -1)
  cov=$(grep -oE 'cov: [0-9]+ ft: [0-9]+' "$OUT/$h/log" | tail -1)
  crashes=$(find "$OUT/$h/crashes" -type f | wc -l)
  inputs=$(find "$corpus" -type f | wc -l)
  if [ "$status" -ne 0 ] && [ "$crashes" -eq 0 ]; then crashes=1; fi
  echo "$h: ${execs:-0} executions, $crashes crashes (${cov:-no coverage line}, corpus $inputs inputs)"
  if [ "$crashes" -ne 0 ]; then
    failed=1
    echo "  log: $OUT/$h/log; inputs: $OUT/$h/crashes/" >&2
    grep -E "ERROR: |runtime error|SUMMARY" "$OUT/$h/log" | head -5 | sed 's/^/  /' >&2
  fi
done
if [ $failed -eq 0 ]; then
  rm -rf "$OUT"
  echo "fuzz: no crashes"
fi
exit $failed
