#!/usr/bin/python3
"""Watches a running pipeline for scripts/soak.sh: frames in and out of each stage (the stages' own
diagnostics), sequence gaps seen here on segmenter_stats (one message per frame the segmenter
handled), CPU and resident memory of the nodelet manager. Prints a line every REPORT seconds and
ends with exactly:  soak: N frames in, N frames out, N lost, memory growth X %

usage: soak_monitor.py NAMESPACE MANAGER_NODE SECONDS WARMUP_SECONDS RATE"""
import os
import sys
import time
import xmlrpc.client

import rosgraph
import rospy
from diagnostic_msgs.msg import DiagnosticArray
from livox_surveillance.msg import SegmenterStats

REPORT = 30.0
CLK = os.sysconf("SC_CLK_TCK")


class Monitor:
    def __init__(self, ns):
        self.diag = {}  # "frame integrator" / "background segmenter" -> {key: value}
        self.stats_msgs = 0
        self.labelled = 0
        self.skipped = 0
        self.seq_gaps = 0
        self.last_seq = None
        self.first_stamp = None  # frame stamps (window starts, ns) of the window counted
        self.last_stamp = None
        self.counting = False
        self.t_pipeline = time.time()  # about when the pipeline started (this monitor starts with it)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.diag_cb, queue_size=50)
        rospy.Subscriber(ns + "/segmenter_stats", SegmenterStats, self.stats_cb, queue_size=1000,
                         tcp_nodelay=True)
        self.ns = ns

    def diag_cb(self, msg):
        for st in msg.status:
            if not st.name.startswith(self.ns.strip("/") + "/") and not st.name.startswith(self.ns + "/"):
                continue
            for stage in ("frame integrator", "background segmenter"):
                if st.name.endswith(stage):
                    self.diag[stage] = {kv.key: kv.value for kv in st.values}
                    self.diag[stage]["__level"] = st.level
                    self.diag[stage]["__message"] = st.message

    def stats_cb(self, msg):
        # roscpp numbers every message a publisher sends over TCP in header.seq: a jump is a
        # message this subscriber never got.
        seq = msg.header.seq
        if self.last_seq is not None and seq > self.last_seq + 1:
            self.seq_gaps += seq - self.last_seq - 1
        self.last_seq = seq
        if not self.counting:
            return
        stamp = msg.header.stamp.to_nsec()
        if self.first_stamp is None:
            self.first_stamp = stamp
        self.last_stamp = max(stamp, self.last_stamp or stamp)
        self.stats_msgs += 1
        if msg.skipped:
            self.skipped += 1
        else:
            self.labelled += 1

    def value(self, stage, key):
        try:
            return int(float(self.diag.get(stage, {}).get(key, 0)))
        except ValueError:
            return 0


def manager_pid(node):
    master = rosgraph.Master("/soak_monitor")
    uri = master.lookupNode(node)
    code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/soak_monitor")
    return int(pid)


def proc_sample(pid):
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    cpu = (int(fields[11]) + int(fields[12])) / CLK  # utime + stime, s
    rss = 0
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                rss = int(line.split()[1]) / 1024.0  # MiB
    return cpu, rss


def main():
    ns, manager, seconds, warmup, rate = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
    rospy.init_node("soak_monitor", disable_signals=True)
    mon = Monitor(ns)
    pid = None
    for _ in range(600):
        try:
            pid = manager_pid(manager)
            break
        except Exception:
            time.sleep(0.1)
    if pid is None:
        print("soak: the nodelet manager %s never came up" % manager)
        return 1
    # Start: once the segmenter has labelled its first frames.
    t0 = time.time()
    while mon.last_seq is None and time.time() - t0 < 60:
        time.sleep(0.1)
    if mon.last_seq is None:
        print("soak: no segmenter_stats within 60 s")
        return 1
    mon.counting = True
    start = time.time()
    cpu0, rss_start = proc_sample(pid)
    in0 = mon.value("frame integrator", "frames")
    labelled0 = mon.value("background segmenter", "frames labelled")
    # The loss counters at the window's start: what was lost before it is not in frames in.
    missing0 = mon.value("frame integrator", "missing packets (estimated from the gaps)")
    empty0 = mon.value("frame integrator", "empty frame windows (frames lost to gaps)")
    missed0 = mon.value("background segmenter", "frames missed (gaps in header.seq)")
    skipped0 = mon.value("background segmenter", "frames skipped")
    gaps0 = mon.seq_gaps
    print("soak: counts since the window opened; missing, duplicates, skipped and missed since the pipeline started")
    print("soak: %s x an Avia (%.2f M points/s) for %.0f s; manager pid %d, resident %.1f MiB at start"
          % (rate, 0.24 * float(rate), seconds, pid, rss_start), flush=True)
    rss_warm = None
    next_report = start + REPORT
    cpu_last, t_last = cpu0, start
    while time.time() - start < seconds:
        time.sleep(0.5)
        now = time.time()
        if rss_warm is None and now - start >= warmup:
            rss_warm = proc_sample(pid)[1]
            print("soak: resident %.1f MiB after the %.0f s warm-up" % (rss_warm, warmup), flush=True)
        if now >= next_report:
            cpu, rss = proc_sample(pid)
            print("soak: %5.0f s | integrator %7d frames, %d packets missing, %d duplicates | segmenter %7d labelled, "
                  "%d skipped, %d missed | subscriber %d stats, %d seq gaps | CPU %3.0f %% | resident %.1f MiB"
                  % (now - start, mon.value("frame integrator", "frames") - in0,
                     mon.value("frame integrator", "missing packets (estimated from the gaps)"),
                     mon.value("frame integrator", "duplicate packets (refused)"),
                     mon.value("background segmenter", "frames labelled") - labelled0,
                     mon.value("background segmenter", "frames skipped"),
                     mon.value("background segmenter", "frames missed (gaps in header.seq)"),
                     mon.stats_msgs, mon.seq_gaps, 100.0 * (cpu - cpu_last) / (now - t_last), rss), flush=True)
            cpu_last, t_last = cpu, now
            next_report += REPORT
    cpu_end, rss_end = proc_sample(pid)
    elapsed = time.time() - start
    stream_end = mon.last_stamp
    # Stop the source and let the stages drain, so that their counters (diagnostics, once a
    # second) and this subscriber's count describe the same frames: the loader of the simulator
    # unloads it from the manager when asked to shut down.
    import rosnode
    rosnode.kill_nodes([ns.rstrip("/") + "/livox_simulator"])
    quiet_since, seen = time.time(), mon.stats_msgs
    while time.time() - quiet_since < 2.0 and time.time() - start - elapsed < 30.0:
        time.sleep(0.2)
        if mon.stats_msgs != seen:
            quiet_since, seen = time.time(), mon.stats_msgs
    time.sleep(2.5)  # two diagnostics cycles after the last frame
    if rss_warm is None:
        rss_warm = rss_start
    integ = mon.diag.get("frame integrator", {})
    seg = mon.diag.get("background segmenter", {})
    integrated = mon.value("frame integrator", "frames") - in0
    missed = mon.value("background segmenter", "frames missed (gaps in header.seq)")
    print("integrator: %d frames (whole run %s), points in %s, late %s, missing packets %s (%s gaps, %s s), "
          "duplicates %s, out of order %s, resets %s, rejected %s"
          % (integrated, integ.get("frames"), integ.get("points in"), integ.get("dropped: late"),
             integ.get("missing packets (estimated from the gaps)"), integ.get("gaps in the packet stream"),
             integ.get("missing stream time (s)"), integ.get("duplicate packets (refused)"),
             integ.get("out-of-order packets"), integ.get("time-jump resets"), integ.get("rejected messages")))
    print("segmenter: %s labelled, %s skipped, %s malformed, %s missed (frames it never received), "
          "callback exceptions %s"
          % (seg.get("frames labelled"), seg.get("frames skipped"), seg.get("frames malformed"), missed,
             seg.get("callback exceptions")))
    print("subscriber: %d segmenter_stats (%d labelled, %d skipped), %d sequence gaps"
          % (mon.stats_msgs, mon.labelled, mon.skipped, mon.seq_gaps))
    print("manager: CPU %.0f %% of one core over %.0f s; resident %.1f MiB at start, %.1f after warm-up, %.1f at the end"
          % (100.0 * (cpu_end - cpu0) / elapsed, elapsed, rss_start, rss_warm, rss_end))
    # Frames in: the 100 ms windows of stream time from the first to the last frame that reached
    # this subscriber (the simulator fills every one); out: those that arrived labelled; lost: the
    # rest, whatever stage lost them (packets missing at the integrator, frames the segmenter
    # missed or skipped, messages this subscriber never got).
    mon.counting = False
    window_ns = int(float(os.environ.get("SOAK_WINDOW", "0.1")) * 1e9)
    frames_in = 0 if mon.first_stamp is None else round((mon.last_stamp - mon.first_stamp) / window_ns) + 1
    frames_out = mon.labelled
    lost = max(0, frames_in - frames_out)
    missing = mon.value("frame integrator", "missing packets (estimated from the gaps)") - missing0
    skipped = mon.value("background segmenter", "frames skipped") - skipped0
    # A gap of n packets loses n frames only when packets and frame windows align: the frames the
    # integrator never made are its empty windows (the missing packets are printed beside them).
    empty = mon.value("frame integrator", "empty frame windows (frames lost to gaps)") - empty0
    counted = empty + (missed - missed0) + skipped + (mon.seq_gaps - gaps0)
    # What the machine delivered: stream time covered per second of wall time (the simulator
    # falls behind the requested speed when it does not get the CPU it needs).
    stream_s = 0.0 if mon.first_stamp is None else (stream_end - mon.first_stamp) * 1e-9 + window_ns * 1e-9
    points = mon.value("frame integrator", "points in")
    print("achieved: %.0f s of stream in %.0f s, %.2fx real time (requested %sx), %.2f M points/s into the integrator "
          "over its whole run" % (stream_s, elapsed, stream_s / elapsed, rate,
                                  points / max(1e-9, start + elapsed - mon.t_pipeline) / 1e6))
    print("lost frames: %d; counted by the stages and this subscriber while the window was open: %d "
          "(frames the integrator never made %d, from %d missing packets; missed by the segmenter %d, skipped %d, "
          "subscriber gaps %d)" % (lost, counted, empty, missing, missed - missed0, skipped, mon.seq_gaps - gaps0))
    growth = 100.0 * (rss_end - rss_warm) / rss_warm
    print("soak: %d frames in, %d frames out, %d lost, memory growth %.1f %%" % (frames_in, frames_out, lost, growth),
          flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
