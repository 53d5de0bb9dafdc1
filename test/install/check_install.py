#!/usr/bin/env python3
"""Checks an installed livox_surveillance from the install space alone (run by test_install in an
environment made only of PREFIX/local_setup.bash): the package, its launch files, rviz config,
scenes, cfg and plugins are found under PREFIX, and pipeline.launch labels frames.
    check_install.py PREFIX SCRATCH_DIR
"""
import os
import signal
import socket
import subprocess
import sys
import time


def fail(msg):
    print("check_install: FAIL: " + msg, flush=True)
    sys.exit(1)


def out(cmd):
    return subprocess.run(cmd, check=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          universal_newlines=True).stdout


def main():
    prefix, scratch = os.path.realpath(sys.argv[1]), sys.argv[2]
    share = os.path.join(prefix, "share", "livox_surveillance")
    found = out(["rospack", "find", "livox_surveillance"]).strip()
    if os.path.realpath(found) != share:
        fail("rospack finds livox_surveillance at %s, not in the install space %s" % (found, share))
    for rel in ["launch/pipeline.launch", "launch/frame_integrator.launch", "launch/background_segmenter.launch",
                "launch/simulator.launch", "rviz/pipeline.rviz", "scenes/courtyard.yaml", "scenes/city_center.yaml",
                "scenes/street.yaml", "cfg/BackgroundSegmenter.cfg", "cfg/FrameIntegrator.cfg", "nodelet_plugins.xml"]:
        if not os.path.isfile(os.path.join(share, rel)):
            fail("%s is not installed" % rel)
    # Real files, not links back into a checkout or a workspace.
    for root, dirs, files in os.walk(share):
        for name in dirs + files:
            path = os.path.join(root, name)
            if not os.path.realpath(path).startswith(prefix + "/"):
                fail("%s leads out of the install space, to %s" % (path, os.path.realpath(path)))
    # Every plugin file the package exports exists, under the install space.
    plugins = [l.split(None, 1) for l in out(["rospack", "plugins", "--attrib=plugin", "nodelet"]).splitlines()]
    ours = [p[1] for p in plugins if p[0] == "livox_surveillance"]
    if not ours:
        fail("livox_surveillance exports no nodelet plugin")
    for path in ours:
        if not os.path.isfile(path) or not os.path.realpath(path).startswith(prefix + "/"):
            fail("exported plugin file %s is missing or outside the install space" % path)
    # The rviz config of gui:=true resolves into the install space.
    args = out(["roslaunch", "--args", "/livox_surveillance/rviz", "livox_surveillance", "pipeline.launch",
                "gui:=true"])
    rviz = [a for a in args.split() if a.endswith(".rviz")]
    if not rviz or not os.path.isfile(rviz[0]) or not os.path.realpath(rviz[0]).startswith(prefix + "/"):
        fail("rviz config of pipeline.launch gui:=true: %s" % args.strip())

    # pipeline.launch on a master of its own: labelled frames must come out.
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    os.environ["ROS_MASTER_URI"] = "http://127.0.0.1:%d" % port
    os.environ["ROS_HOSTNAME"] = "127.0.0.1"
    log_path = os.path.join(scratch, "pipeline.log")
    with open(log_path, "w") as log:
        launch = subprocess.Popen(["roslaunch", "-p", str(port), "livox_surveillance", "pipeline.launch"],
                                  stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        import rospy
        from sensor_msgs.msg import PointCloud2
        deadline = time.time() + 60
        while True:
            try:
                import rosgraph
                if rosgraph.Master("/check_install").is_online():
                    break
            except Exception:
                pass
            if time.time() > deadline or launch.poll() is not None:
                fail("no master came up; pipeline log:\n" + open(log_path).read())
            time.sleep(0.2)
        rospy.init_node("check_install", anonymous=True, disable_signals=True)
        got = []
        rospy.Subscriber("/livox_surveillance/labeled", PointCloud2, lambda m: got.append(m))
        while len(got) < 5 and time.time() < deadline and launch.poll() is None:
            time.sleep(0.1)
        if len(got) < 5:
            fail("%d labelled frames in 60 s; pipeline log:\n%s" % (len(got), open(log_path).read()))
        fields = [f.name for f in got[-1].fields]
        if "label" not in fields or got[-1].width * got[-1].height < 1000:
            fail("labelled frame without labels or points: fields %s, %d points" %
                 (fields, got[-1].width * got[-1].height))
        print("check_install: %d labelled frames of %d points from the install space at %s" %
              (len(got), got[-1].width * got[-1].height, prefix), flush=True)
    finally:
        if launch.poll() is None:
            os.killpg(launch.pid, signal.SIGINT)
            try:
                launch.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(launch.pid, signal.SIGKILL)
                launch.wait()
    log = open(log_path).read()
    for bad in ["Skipping XML Document", "Failed to load nodelet", "[FATAL]"]:
        if bad in log:
            fail("pipeline log contains '%s':\n%s" % (bad, log))


if __name__ == "__main__":
    main()
