#!/usr/bin/env bash
# Installs what livox_surveillance needs (Debian bookworm packages), makes the catkin workspace
# beside the sources and builds it in Release. Idempotent; quiet when everything is present.
#   scripts/setup.sh [--tests] [--sanitize]
#     --tests     also builds the test binaries
#     --sanitize  builds with AddressSanitizer + UndefinedBehaviorSanitizer (halt on the first
#                 report) in a workspace of its own, .ws-asan (LIVOX_WS overrides), never .ws
set -euo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH   # ROS's Python tools need Debian's python3
export DEBIAN_FRONTEND=noninteractive

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD_TESTS=0
SANITIZE=0
for a in "$@"; do
  case "$a" in
    --tests) BUILD_TESTS=1 ;;
    --sanitize) SANITIZE=1 ;;
    *) echo "usage: setup.sh [--tests] [--sanitize]" >&2; exit 2 ;;
  esac
done
if [ $SANITIZE -eq 1 ]; then WS=${LIVOX_WS:-$ROOT/.ws-asan}; else WS=${LIVOX_WS:-$ROOT/.ws}; fi

PACKAGES=(
  build-essential cmake catkin ros-base-dev pluginlib-dev libnodeletlib-dev libnodelet-dev
  libnodelet-topic-tools-dev libtopic-tools-dev libpcl-dev libpcl-ros-dev libpcl-conversions-dev
  libpcl-msgs-dev libopencv-dev libcv-bridge-dev libceres-dev libflann-dev libeigen3-dev
  libyaml-cpp-dev libtiff-dev libgtest-dev libtf2-ros-dev libtf2-eigen-dev libtf2-sensor-msgs-dev
  libtf2-geometry-msgs-dev libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure
  libdiagnostic-updater-dev libimage-transport-dev libvisualization-msgs-dev libstd-srvs-dev librosbag-dev python3-rosbag
  librostest-dev python3-rostest python3-roslaunch python3-rostopic python3-rosmsg python3-rosnode
  python3-rosservice python3-rosparam rospack-tools rosbash python3-sensor-msgs python3-geometry-msgs
  python3-std-msgs python3-std-srvs python3-visualization-msgs python3-tf2-msgs
  python3-diagnostic-msgs python3-numpy python3-yaml librviz-dev rviz xvfb xauth imagemagick
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO=sudo
  APT_LOG=$(mktemp "${TMPDIR:-/tmp}/livox_surveillance_apt.XXXXXX")
  { $SUDO apt-get update -qq && $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"; } >"$APT_LOG" 2>&1 || {
    echo "setup: apt-get install failed; see $APT_LOG" >&2
    tail -20 "$APT_LOG" >&2
    exit 1
  }
  rm -f "$APT_LOG"
fi

# The package folder of the workspace is a real folder whose entries link to the checkout's
# top-level entries, all but the workspace itself. Linking the whole checkout would put the
# workspace inside its own src/: rosrun's `find -L`, rospack and roslib would walk into the
# build tree and report a file-system loop on every call. Refreshed on every run, so entries
# added to the checkout appear and removed ones disappear.
PKG="$WS/src/livox_surveillance"
mkdir -p "$WS/src"
[ -L "$PKG" ] && rm "$PKG"   # a workspace made by an earlier version linked the whole checkout
mkdir -p "$PKG"
for link in "$PKG"/* "$PKG"/.[!.]*; do
  [ -L "$link" ] && [ ! -e "$ROOT/$(basename "$link")" ] && rm "$link"
done
WS_REAL=$(cd "$WS" && pwd -P)
for entry in "$ROOT"/* "$ROOT"/.[!.]*; do
  [ -e "$entry" ] || continue
  name=$(basename "$entry")
  [ "$name" = .git ] && continue
  # Neither workspace goes into the other's package folder (.ws, .ws-asan): rospack would walk it.
  case "$name" in .ws|.ws-*) continue ;; esac
  [ "$(cd "$entry" 2>/dev/null && pwd -P)" = "$WS_REAL" ] && continue
  ln -sfn "$entry" "$PKG/$name"
done

cd "$WS"
JOBS=$(nproc)
BUILD_ARGS=(-DCMAKE_BUILD_TYPE=Release)
if [ $SANITIZE -eq 1 ]; then
  # -O1 -g1: readable stacks at half the compile time of -O2 -g. Halt on the first report of
  # either sanitizer (-fno-sanitize-recover=all), so a finding fails its test.
  # EIGEN_MALLOC_ALREADY_ALIGNED=1: Eigen turns it off under ASan (__SANITIZE_ADDRESS__) and then
  # frees with its hand-made aligned free, while Debian's PCL, built without ASan, allocates the
  # same PointCloud vectors with plain malloc in its out-of-line template code: a free 8 bytes
  # before the block (heap-buffer-overflow in SpatialRefinement::cluster(), background_segmenter.test).
  # Both sides must agree; glibc's and ASan's malloc align to 16 bytes on x86_64.
  SAN="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
  BUILD_ARGS=(-DCMAKE_BUILD_TYPE=Sanitize "-DCMAKE_CXX_FLAGS_SANITIZE=-O1 -g1 $SAN" "-DCMAKE_C_FLAGS_SANITIZE=-O1 -g1 $SAN"
    "-DCMAKE_EXE_LINKER_FLAGS=$SAN" "-DCMAKE_SHARED_LINKER_FLAGS=$SAN" "-DCMAKE_MODULE_LINKER_FLAGS=$SAN")
fi
# Test targets are outside 'all' and built only when asked: they are much of the compile time.
# LIVOX_BUILD_TARGETS (make targets, space-separated) builds only those instead of 'all'.
# shellcheck disable=SC2086
catkin_make "${BUILD_ARGS[@]}" -DPYTHON_EXECUTABLE=/usr/bin/python3 \
  -DCATKIN_ENABLE_TESTING=1 -j"$JOBS" ${LIVOX_BUILD_TARGETS:-} >"$WS/build.log" 2>&1 || {
  echo "setup: build failed; the end of $WS/build.log:" >&2
  grep -E "error|Error" "$WS/build.log" | head -40 >&2
  tail -30 "$WS/build.log" >&2
  exit 1
}
if [ $BUILD_TESTS -eq 1 ]; then
  catkin_make tests -j"$JOBS" >>"$WS/build.log" 2>&1 || {
    echo "setup: building the tests failed; the end of $WS/build.log:" >&2
    grep -E "error|Error" "$WS/build.log" | head -40 >&2
    tail -30 "$WS/build.log" >&2
    exit 1
  }
fi
echo "setup: built $WS (source $WS/devel/setup.bash to use it)"
