<?xml version="1.0"?>
<!-- The test nodelets of livox_surveillance as a package of their own, so that the installed
     livox_surveillance exports no plugin file it does not install (see nodelet_core#40). It is
     never built or installed: rostests that load a test nodelet put this folder on their manager's
     ROS_PACKAGE_PATH; the library is livox_surveillance_test_nodelets, built by `make tests`.
     Nested in the package, it is invisible to catkin and rospack crawls, which stop at the first
     package.xml. -->
<package format="2">
  <name>livox_surveillance_test_plugins</name>
  <version>0.1.0</version>
  <description>Test-only nodelets of livox_surveillance (ZeroCopyProbe).</description>
  <maintainer email="maintainers@livox-surveillance.org">livox_surveillance maintainers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>nodelet</exec_depend>
  <export>
    <nodelet plugin="${prefix}/test_nodelet_plugins.xml"/>
  </export>
</package>
