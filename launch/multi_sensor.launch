<launch>
  <!-- N sensors (1-4) in ONE nodelet manager, each in its own namespace sensorK with its own
       frame id (sensorK_frame), scene and background model file: frames of one sensor never
       reach another's segmenter (relative topic names inside each namespace). Simulated by
       default; sim:=false integrates live drivers on /sensorK/livox/lidar. -->
  <arg name="sensors" default="3" doc="Number of sensors, 1 to 4"/>
  <arg name="manager" default="livox_manager" doc="Name of the one nodelet manager (top level)"/>
  <arg name="sim" default="true" doc="Simulated sensors (courtyard, city_center, street, courtyard seed 2); false: live drivers"/>
  <arg name="model_dir" default="" doc="Folder of the model files sensorK.bin (empty: not persisted)"/>
  <arg name="speed" default="1.0" doc="Simulator speed-up over real time"/>

  <arg name="persist" value="$(eval model_dir != '')"/>
  <arg name="worker_threads" default="6" doc="Worker threads of the one manager (nodelet's default: one per core). With two on two cores the three segmenters fell to 4-9 Hz on a loaded machine while their integrators made 10 Hz; with six they kept 8.6-11 Hz (README, Reliability)"/>
  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true">
    <param name="num_worker_threads" value="$(arg worker_threads)"/>
  </node>
  <include file="$(find livox_surveillance)/launch/sensor_chain.launch" ns="sensor1">
    <arg name="manager" value="/$(arg manager)"/>
    <arg name="sim" value="$(arg sim)"/>
    <arg name="scene" value="courtyard"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="frame_id" value="sensor1_frame"/>
    <arg name="model_path" value="$(eval model_dir + '/sensor1.bin' if persist else '')"/>
  </include>
  <include file="$(find livox_surveillance)/launch/sensor_chain.launch" ns="sensor2" if="$(eval sensors >= 2)">
    <arg name="manager" value="/$(arg manager)"/>
    <arg name="sim" value="$(arg sim)"/>
    <arg name="scene" value="city_center"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="frame_id" value="sensor2_frame"/>
    <arg name="model_path" value="$(eval model_dir + '/sensor2.bin' if persist else '')"/>
  </include>
  <include file="$(find livox_surveillance)/launch/sensor_chain.launch" ns="sensor3" if="$(eval sensors >= 3)">
    <arg name="manager" value="/$(arg manager)"/>
    <arg name="sim" value="$(arg sim)"/>
    <arg name="scene" value="street"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="frame_id" value="sensor3_frame"/>
    <arg name="model_path" value="$(eval model_dir + '/sensor3.bin' if persist else '')"/>
  </include>
  <include file="$(find livox_surveillance)/launch/sensor_chain.launch" ns="sensor4" if="$(eval sensors >= 4)">
    <arg name="manager" value="/$(arg manager)"/>
    <arg name="sim" value="$(arg sim)"/>
    <arg name="scene" value="courtyard"/>
    <arg name="seed" value="2"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="frame_id" value="sensor4_frame"/>
    <arg name="model_path" value="$(eval model_dir + '/sensor4.bin' if persist else '')"/>
  </include>
</launch>
