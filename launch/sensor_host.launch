<launch>
  <!-- The sensor host's half of a pipeline split over two machines: the driver (or the
       simulator), the frame integrator and the background segmenter in one manager next to the
       sensor, so that only labelled frames and the dense background leave the host. The other
       half is server.launch (interpolation, registration, rviz), in the same namespace. Started
       from the server with address:=HOST (roslaunch starts it there over ssh, see the README),
       or on the host itself with address empty. -->
  <arg name="ns" default="livox_surveillance" doc="Namespace of both halves' nodes and topics"/>
  <arg name="manager" default="sensor_manager" doc="Name of this half's nodelet manager"/>
  <arg name="address" default="" doc="Host name or IP address of the sensor host (empty: this machine)"/>
  <arg name="env_loader" default="/opt/livox_surveillance/env.sh" doc="Script on the sensor host that sources its workspace (roslaunch's env-loader)"/>
  <arg name="respawn" default="false" doc="Restart the manager when it dies, and reload the nodelets"/>
  <arg name="sim" default="true" doc="Run the built-in simulator; false: a live livox_ros_driver on driver_topic"/>
  <arg name="driver_topic" default="/livox/lidar" doc="Topic of the live driver"/>
  <arg name="scene" default="courtyard" doc="Simulator scene"/>
  <arg name="sensor" default="avia" doc="Lattice preset"/>
  <arg name="model_path" default="" doc="Background model file on the sensor host (empty: not persisted)"/>

  <!-- Always declared, and the default for every node below (including files carry the default
       on to what follows them, so each half names its own): "localhost" runs them here, without ssh. -->
  <machine name="sensor_host" address="$(eval address or 'localhost')" env-loader="$(arg env_loader)" default="true"/>
  <group ns="$(arg ns)">
    <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"
          required="$(eval not respawn)" respawn="$(arg respawn)"/>
    <!-- With respawn: restarts the loaders a killed manager left behind (a loader whose bond had
         seen a single heartbeat never notices the manager's death; see src/tools/loader_watchdog.cpp). -->
    <node pkg="livox_surveillance" type="loader_watchdog" name="loader_watchdog" args="$(arg manager)"
          if="$(arg respawn)" respawn="true" output="screen"/>
    <include file="$(find livox_surveillance)/launch/sensor_chain.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="respawn" value="$(arg respawn)"/>
      <arg name="sim" value="$(arg sim)"/>
      <arg name="driver_topic" value="$(arg driver_topic)"/>
      <arg name="scene" value="$(arg scene)"/>
      <arg name="sensor" value="$(arg sensor)"/>
      <arg name="model_path" value="$(arg model_path)"/>
    </include>
  </group>
</launch>
