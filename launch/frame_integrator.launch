<launch>
  <!-- The Livox frame integrator, loaded into an existing nodelet manager. -->
  <arg name="manager" default="livox_manager" doc="Name of the nodelet manager to load into (resolved in this namespace)"/>
  <arg name="respawn" default="false" doc="Load this nodelet again when its loader exits, as it does when the manager dies (set with a respawning manager)"/>
  <arg name="input_type" default="custom" doc="custom (livox_ros_driver/CustomMsg) or pointcloud2"/>
  <arg name="sensor" default="avia" doc="Lattice preset: avia, horizon, mid40, mid70, mid360, hap"/>
  <arg name="integration_time" default="0.1" doc="Frame length in seconds (0.01 - 10)"/>
  <arg name="input" default="livox/lidar" doc="Driver topic to integrate"/>
  <arg name="max_time_jump" default="86400.0" doc="Seconds: packets this far from the stream's recent time are refused (time-sync glitches); 10 agreeing packets adopt a new time"/>

  <node pkg="nodelet" type="nodelet" name="frame_integrator" args="load livox_surveillance/FrameIntegrator $(arg manager)" respawn="$(arg respawn)"
        output="screen">
    <remap from="livox/lidar" to="$(arg input)"/>
    <param name="input_type" value="$(arg input_type)"/>
    <param name="sensor" value="$(arg sensor)"/>
    <param name="integration_time" value="$(arg integration_time)"/>
    <param name="max_time_jump" value="$(arg max_time_jump)"/>
  </node>
</launch>
