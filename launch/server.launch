<launch>
  <!-- The server's half of a pipeline split over two machines (the other is sensor_host.launch):
       background interpolation, registration and rviz in a manager of their own, fed over the
       network with the sensor host's labelled frames and dense background. -->
  <arg name="ns" default="livox_surveillance" doc="Namespace of both halves' nodes and topics"/>
  <arg name="manager" default="server_manager" doc="Name of this half's nodelet manager"/>
  <arg name="address" default="" doc="Host name or IP address of the server (empty: this machine)"/>
  <arg name="env_loader" default="/opt/livox_surveillance/env.sh" doc="Script on the server that sources its workspace (roslaunch's env-loader)"/>
  <arg name="sensor" default="avia" doc="Lattice preset (the sensor host's)"/>
  <arg name="registration" default="false" doc="Run the registration on the sensor host's background cloud"/>
  <arg name="correspondences_file" default="" doc="Registration: solve_pnp's correspondences YAML (empty: no camera stage)"/>
  <arg name="reference_file" default="" doc="Registration: PCD of the reference cloud (empty: no reference stage)"/>
  <arg name="gui" default="false" doc="Open rviz with rviz/pipeline.rviz"/>

  <!-- Always declared, and the default for every node below (including files carry the default
       on to what follows them, so each half names its own): "localhost" runs them here, without ssh. -->
  <machine name="server" address="$(eval address or 'localhost')" env-loader="$(arg env_loader)" default="true"/>
  <group ns="$(arg ns)">
    <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true"/>
    <include file="$(find livox_surveillance)/launch/background_interpolator.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="sensor" value="$(arg sensor)"/>
    </include>
    <include file="$(find livox_surveillance)/launch/registration.launch" if="$(arg registration)">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="correspondences_file" value="$(arg correspondences_file)"/>
      <arg name="reference_file" value="$(arg reference_file)"/>
      <arg name="reset_service" value="background_segmenter/reset_model"/>
    </include>
    <node pkg="rviz" type="rviz" name="rviz" args="-d $(find livox_surveillance)/rviz/pipeline.rviz" if="$(arg gui)"/>
  </group>
</launch>
