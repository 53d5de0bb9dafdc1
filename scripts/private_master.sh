# Sourced (not run) by the scripts that start the pipeline on a master of their own
# (run_pipeline.sh, soak.sh), so that a user's running ROS system is not disturbed:
#   source "$ROOT/scripts/private_master.sh"
#   livox_private_master          # set-up + workspace, then PORT, ROS_MASTER_URI, ROS_HOSTNAME
#   roslaunch -p "$PORT" ... &
#   livox_wait_for_master $!      # until the master answers (or the launch has died)
# Needs ROOT (the checkout) and WS (its workspace) set by the caller.

livox_private_master() {
  bash "$ROOT/scripts/setup.sh" || return 1
  set +u
  source "$WS/devel/setup.bash"
  set -u
  # A free port of this machine, chosen by the kernel; the master of roslaunch -p takes it.
  PORT=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  export ROS_MASTER_URI=http://127.0.0.1:$PORT
  export ROS_HOSTNAME=127.0.0.1
}

# Waits (at most 30 s) for the private master of the roslaunch of PID $1 to answer, so the first
# line a user sees is not roscpp's red "Failed to contact master ... Retrying".
livox_wait_for_master() {
  local pid=$1
  for _ in $(seq 300); do
    rosnode list >/dev/null 2>&1 && return 0
    kill -0 "$pid" 2>/dev/null || return 1
    sleep 0.1
  done
  return 1
}
