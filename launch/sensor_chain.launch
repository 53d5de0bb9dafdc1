<launch>
  <!-- One sensor's chain (simulator or live driver -> frame integrator -> background segmenter),
       loaded into an existing nodelet manager, in the namespace this file is included in. Used
       by multi_sensor.launch (several sensors in one manager) and sensor_host.launch. -->
  <arg name="manager" default="/livox_manager" doc="Nodelet manager to load into (an absolute name when it lives in another namespace)"/>
  <arg name="respawn" default="false" doc="Load the nodelets again when their loaders exit (set with a respawning manager)"/>
  <arg name="sim" default="true" doc="Run the simulator; false: integrate a live livox_ros_driver on driver_topic"/>
  <arg name="driver_topic" default="livox/lidar" doc="Topic of the live driver (sim:=false)"/>
  <arg name="scene" default="courtyard" doc="Simulator scene: courtyard, city_center, street or a .yaml path"/>
  <arg name="seed" default="1" doc="Simulator random seed"/>
  <arg name="speed" default="1.0" doc="Simulator speed-up over real time"/>
  <arg name="frame_id" default="livox_frame" doc="Sensor frame of this sensor's points (one per sensor)"/>
  <arg name="sensor" default="avia" doc="Lattice preset of the integrator and the segmenter"/>
  <arg name="model_path" default="" doc="This sensor's background model file (empty: not persisted)"/>
  <arg name="autosave_interval" default="60.0" doc="Seconds between autosaves of the model"/>

  <include file="$(find livox_surveillance)/launch/simulator.launch" if="$(arg sim)">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="scene" value="$(arg scene)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="frame_id" value="$(arg frame_id)"/>
  </include>
  <include file="$(find livox_surveillance)/launch/frame_integrator.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="sensor" value="$(arg sensor)"/>
    <arg name="input" value="$(eval 'livox/lidar' if sim else driver_topic)"/>
  </include>
  <include file="$(find livox_surveillance)/launch/background_segmenter.launch">
    <arg name="manager" value="$(arg manager)"/>
    <arg name="respawn" value="$(arg respawn)"/>
    <arg name="sensor" value="$(arg sensor)"/>
    <arg name="model_path" value="$(arg model_path)"/>
    <arg name="autosave_interval" value="$(arg autosave_interval)"/>
  </include>
</launch>
