#!/usr/bin/env python3
"""rostest node: with the pipeline running, rviz loads rviz/pipeline.rviz under xvfb-run; the test
asserts that rviz starts and stays up without errors and that a screenshot of the screen
(import -window root) shows a rendered scene, not a blank window."""
import os
import re
import subprocess
import sys
import unittest

import rospkg
import rospy
import rostest
from sensor_msgs.msg import PointCloud2

PKG = 'livox_surveillance'


class RvizCheck(unittest.TestCase):
    def test_rviz_shows_the_pipeline(self):
        rospy.init_node('rviz_check')
        ns = rospy.get_param('~ns', '/livox_surveillance')
        settle = float(rospy.get_param('~settle', 15.0))
        # rviz is only worth starting once frames flow.
        rospy.wait_for_message(ns + '/frames', PointCloud2, timeout=60)

        config = os.path.join(rospkg.RosPack().get_path(PKG), 'rviz', 'pipeline.rviz')
        self.assertTrue(os.path.isfile(config), 'missing ' + config)
        out_dir = os.path.join(rospkg.get_ros_home(), 'test_artifacts')
        os.makedirs(out_dir, exist_ok=True)
        shot = os.path.join(out_dir, 'rviz_pipeline.png')
        log = os.path.join(out_dir, 'rviz_pipeline.log')
        for f in (shot, log):
            if os.path.exists(f):
                os.remove(f)
        # rviz in the pipeline's namespace, so that the config's relative topics resolve there.
        script = ('rviz -d {config} __ns:={ns} __name:=rviz_check_viewer > {log} 2>&1 & pid=$!; '
                  'sleep {settle}; import -window root {shot}; '
                  'if kill -0 $pid 2>/dev/null; then echo RVIZ_ALIVE; fi; kill -INT $pid; wait $pid').format(
                      config=config, ns=ns, log=log, settle=settle, shot=shot)
        result = subprocess.run(['xvfb-run', '-a', '-s', '-screen 0 1024x768x24', 'bash', '-c', script],
                                capture_output=True, text=True, timeout=settle + 90)
        with open(log) as f:
            rviz_output = f.read()
        self.assertIn('RVIZ_ALIVE', result.stdout,
                      'rviz exited before the screenshot:\n' + rviz_output + result.stderr)
        errors = [l for l in rviz_output.splitlines() if re.search(r'\[ERROR\]|\[FATAL\]|Segmentation', l)]
        self.assertEqual(errors, [], 'rviz reported errors:\n' + '\n'.join(errors))
        self.assertTrue(os.path.isfile(shot), 'no screenshot was saved: ' + result.stderr)

        # A blank screen has one colour; rviz with points has the panels' greys and the
        # rainbow of intensities: measure the spread and the number of distinct colours.
        stats = subprocess.run(['convert', shot, '-format', '%[fx:standard_deviation] %k', 'info:'],
                               capture_output=True, text=True, check=True).stdout.split()
        spread, colours = float(stats[0]), int(stats[1])
        rospy.loginfo('rviz screenshot %s: standard deviation %.3f, %d colours', shot, spread, colours)
        self.assertGreater(spread, 0.05, 'screenshot looks blank (standard deviation %.3f)' % spread)
        self.assertGreater(colours, 200, 'screenshot has only %d colours: no rendered points' % colours)


if __name__ == '__main__':
    rostest.rosrun(PKG, 'rviz_check', RvizCheck, sys.argv)
