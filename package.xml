<?xml version="1.0"?>
<package format="3">
  <name>livox_surveillance</name>
  <version>0.1.0</version>
  <description>
    Turns a fixed-mounted Livox lidar with Non-Repetitive Circular Scanning (Avia, Horizon,
    Mid-40/70/360, HAP) into a real-time 3D surveillance camera: frame integration into a
    spherical range image, Mixture-of-Gaussians background segmentation, background
    interpolation and registration, as nodelets sharing clouds without copies.
  </description>
  <maintainer email="maintainers@livox-surveillance.org">livox_surveillance maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>image_transport</depend>
  <depend>rosbag</depend>
  <depend>topic_tools</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>pcl_conversions</depend>
  <depend>cv_bridge</depend>
  <depend>visualization_msgs</depend>
  <depend>roslib</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2_msgs</depend>
  <depend>eigen</depend>
  <depend>libpcl-all-dev</depend>
  <depend>libopencv-dev</depend>
  <depend>libceres-dev</depend>
  <depend>yaml-cpp</depend>
  <depend>libtiff-dev</depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>gtest</test_depend>
  <exec_depend>rviz</exec_depend>
  <exec_depend>roslaunch</exec_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
