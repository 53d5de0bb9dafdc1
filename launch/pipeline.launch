<launch>
  <!-- The whole pipeline in one nodelet manager. With no arguments: the simulated sensor
       (courtyard) -> frame integrator -> background segmenter -> background interpolator. bag:=FILE plays a recording instead, sim:=false waits
       for a live livox_ros_driver, gui:=true opens rviz. Every stage is loaded into the same
       manager, so frames pass between them as shared pointers. -->
  <arg name="ns" default="livox_surveillance" doc="Namespace of all nodes and topics (several sensors can run side by side)"/>
  <arg name="manager" default="livox_manager" doc="Name of the nodelet manager"/>
  <arg name="respawn" default="false" doc="Restart the nodelet manager when it dies, and reload every nodelet into it (the default, false, ends the whole launch instead: the manager is required)"/>
  <arg name="sim" default="true" doc="Run the built-in simulator (ignored when bag is given)"/>
  <arg name="bag" default="" doc="Play this bag (rosbag play --clock, /use_sim_time) instead of the simulator"/>
  <arg name="bag_rate" default="1.0" doc="Playback rate of the bag"/>
  <arg name="driver_topic" default="/livox/lidar" doc="Topic of the live driver or of the bag's points"/>
  <arg name="gui" default="false" doc="Open rviz with rviz/pipeline.rviz"/>
  <arg name="scene" default="courtyard" doc="Simulator scene: courtyard, city_center, street or a .yaml path"/>
  <arg name="seed" default="1" doc="Simulator random seed"/>
  <arg name="speed" default="1.0" doc="Simulator speed-up over real time"/>
  <arg name="replay_period" default="0.0" doc="Simulator: 0 casts every packet; else the first replay_period seconds are replayed in a loop (soak runs)"/>
  <arg name="scan_pattern" default="" doc="Simulator scan pattern: an official table (.csv, or .npy parts separated by spaces); empty: the built-in Avia rosette"/>
  <arg name="format" default="custom" doc="Points as custom (livox_ros_driver/CustomMsg) or pointcloud2, for simulator and integrator"/>
  <arg name="sensor" default="avia" doc="Lattice preset of the integrator: avia, horizon, mid40, mid70, mid360, hap"/>
  <arg name="integration_time" default="0.1" doc="Frame length in seconds"/>
  <arg name="model_path" default="" doc="Background model file of the segmenter: loaded at start, autosaved, saved on shutdown (empty: not persisted)"/>
  <arg name="absorb_time" default="30.0" doc="Seconds after which a stopped object becomes background"/>
  <arg name="registration" default="true" doc="Run the registration (job 4) on the segmenter's background: mount monitoring always; on the simulator the camera stage (its correspondences, camera_info) and the reference stage (its survey cloud, started from reference &lt;- camera &lt;- lidar); else the camera / reference stages when their files are given"/>
  <arg name="monitor_interval" default="10.0" doc="Registration: seconds between mount checks (0: off)"/>
  <arg name="monitor_window" default="1.0" doc="Registration: seconds of live frames accumulated for one mount check (0: the newest frame alone)"/>
  <arg name="monitor_voxel" default="0.1" doc="Registration: finest voxel (m) of a mount check's pyramid"/>
  <arg name="knock_time" default="-1.0" doc="Simulator: scene time (s) of a knock on the mount (negative: none)"/>
  <arg name="knock_yaw_deg" default="1.0" doc="Simulator: yaw of the knock, degrees"/>
  <arg name="rain_share" default="-1" doc="Simulator weather: share of rays returning from rain drops at 0.5-15 m (0-0.9); negative: the scene's own"/>
  <arg name="rain_mm_h" default="-1" doc="Simulator weather: rain intensity, mm/h (10: 2 % of the rays); negative: the scene's own"/>
  <arg name="snow_mm_h" default="-1" doc="Simulator weather: snow intensity, mm/h water equivalent; negative: the scene's own"/>
  <arg name="flagged" default="-1" doc="Simulator weather: share of weather returns the firmware flags in the tag (0.7 when the scene does not say); negative: the scene's own"/>
  <arg name="fog_visibility" default="-1" doc="Simulator weather: fog of this visibility, m; negative: the scene's own"/>
  <arg name="fog_start" default="-1" doc="Simulator weather: scene time (s) the fog sets in; negative: the scene's own"/>
  <arg name="dust_range" default="-1" doc="Simulator weather: a dust burst (radius 2 m) this far along the sensor axis, 12-27 s, m; negative: the scene's own"/>
  <arg name="wind_amplitude" default="-1" doc="Simulator weather: wind: every swaying part sways about this amplitude, m; negative: the scene's own"/>
  <arg name="wind_frequency" default="-1" doc="Simulator weather: wind: ... at about this frequency, Hz (1 when the scene does not say); negative: the scene's own"/>
  <arg name="wind_gust" default="-1" doc="Simulator weather: wind: relative amplitude increase in gusts; negative: the scene's own"/>
  <arg name="wind_scale" default="-1" doc="Simulator weather: wind: every swaying part's own amplitude times this (instead of wind_amplitude); negative: the scene's own"/>
  <arg name="wind_frequency_scale" default="-1" doc="Simulator weather: wind: with wind_scale, every part's own frequency times this; negative: the scene's own"/>
  <arg name="dual_return" default="false" doc="Simulator weather: Avia dual-return mode"/>
  <arg name="correspondences_file" default="" doc="Registration: solve_pnp's correspondences YAML (empty: no camera stage)"/>
  <arg name="reference_file" default="" doc="Registration: PCD of the reference cloud in frame 'site' (empty: no reference stage)"/>

  <arg name="play" value="$(eval bag != '')"/>
  <arg name="simulate" value="$(eval sim and bag == '')"/>
  <param name="/use_sim_time" value="true" if="$(arg play)"/>

  <group ns="$(arg ns)">
    <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"
          required="$(eval not respawn)" respawn="$(arg respawn)"/>
    <!-- With respawn: restarts the loaders a killed manager left behind (a loader whose bond had
         seen a single heartbeat never notices the manager's death; see src/tools/loader_watchdog.cpp). -->
    <node pkg="livox_surveillance" type="loader_watchdog" name="loader_watchdog" args="$(arg manager)"
          if="$(arg respawn)" respawn="true" output="screen"/>

    <!-- Source of points: the simulator, a bag, or a live driver. -->
    <include file="$(find livox_surveillance)/launch/simulator.launch" if="$(arg simulate)">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="respawn" value="$(arg respawn)"/>
      <arg name="scene" value="$(arg scene)"/>
      <arg name="seed" value="$(arg seed)"/>
      <arg name="speed" value="$(arg speed)"/>
      <arg name="replay_period" value="$(arg replay_period)"/>
      <arg name="scan_pattern" value="$(arg scan_pattern)"/>
      <arg name="format" value="$(arg format)"/>
      <arg name="knock_time" value="$(arg knock_time)"/>
      <arg name="knock_yaw_deg" value="$(arg knock_yaw_deg)"/>
      <arg name="rain_share" value="$(arg rain_share)"/>
      <arg name="rain_mm_h" value="$(arg rain_mm_h)"/>
      <arg name="snow_mm_h" value="$(arg snow_mm_h)"/>
      <arg name="flagged" value="$(arg flagged)"/>
      <arg name="fog_visibility" value="$(arg fog_visibility)"/>
      <arg name="fog_start" value="$(arg fog_start)"/>
      <arg name="dust_range" value="$(arg dust_range)"/>
      <arg name="wind_amplitude" value="$(arg wind_amplitude)"/>
      <arg name="wind_frequency" value="$(arg wind_frequency)"/>
      <arg name="wind_gust" value="$(arg wind_gust)"/>
      <arg name="wind_scale" value="$(arg wind_scale)"/>
      <arg name="wind_frequency_scale" value="$(arg wind_frequency_scale)"/>
      <arg name="dual_return" value="$(arg dual_return)"/>
    </include>
    <node pkg="rosbag" type="play" name="bag_player" args="--clock --quiet --rate $(arg bag_rate) $(arg bag)"
          if="$(arg play)" required="true">
      <!-- rosbag play advertises "clock" relative to its namespace: /use_sim_time nodes need /clock. -->
      <remap from="clock" to="/clock"/>
      <!-- Recorded driver topics are absolute; bring them into this namespace. -->
      <remap from="/livox/lidar" to="livox/lidar"/>
      <remap from="/livox/ground_truth" to="livox/ground_truth"/>
      <remap from="/livox/ground_truth_objects" to="livox/ground_truth_objects"/>
      <remap from="/livox/background_range_image" to="livox/background_range_image"/>
    </node>

    <!-- Stage 1: frames and range images. -->
    <include file="$(find livox_surveillance)/launch/frame_integrator.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="respawn" value="$(arg respawn)"/>
      <arg name="input_type" value="$(arg format)"/>
      <arg name="sensor" value="$(arg sensor)"/>
      <arg name="integration_time" value="$(arg integration_time)"/>
      <arg name="input" value="$(eval 'livox/lidar' if (simulate or play) else driver_topic)"/>
    </include>

    <!-- Stage 2: foreground / background labels against the MoG background model. -->
    <include file="$(find livox_surveillance)/launch/background_segmenter.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="respawn" value="$(arg respawn)"/>
      <arg name="sensor" value="$(arg sensor)"/>
      <arg name="integration_time" value="$(arg integration_time)"/>
      <arg name="model_path" value="$(arg model_path)"/>
      <arg name="absorb_time" value="$(arg absorb_time)"/>
    </include>

    <!-- Stage 3: objects removed from the dense background as polygons, the holes filled. -->
    <include file="$(find livox_surveillance)/launch/background_interpolator.launch">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="respawn" value="$(arg respawn)"/>
      <arg name="sensor" value="$(arg sensor)"/>
    </include>

    <!-- Stage 4: registration and mount monitoring on the dense background. On the simulator it
         takes the simulated camera, its target correspondences and the survey reference, and the
         camera's surveyed pose from tf for the coarse chain; the lidar keeps the simulator's world
         as its tf parent (the reference hangs below it). -->
    <include file="$(find livox_surveillance)/launch/registration.launch" if="$(arg registration)">
      <arg name="manager" value="$(arg manager)"/>
      <arg name="respawn" value="$(arg respawn)"/>
      <arg name="correspondences_file" value="$(arg correspondences_file)"/>
      <arg name="reference_file" value="$(arg reference_file)"/>
      <arg name="reset_service" value="background_segmenter/reset_model"/>
      <arg name="monitor_interval" value="$(arg monitor_interval)"/>
      <arg name="monitor_window" value="$(arg monitor_window)"/>
      <arg name="monitor_voxel" value="$(arg monitor_voxel)"/>
      <arg name="correspondences" value="$(eval 'camera/correspondences' if simulate else 'correspondences')"/>
      <arg name="camera_info" value="$(eval 'camera/camera_info' if simulate else 'camera_info')"/>
      <arg name="image" value="$(eval 'camera/image' if simulate else 'image')"/>
      <arg name="camera_pose_frame" value="$(eval 'camera_surveyed' if simulate else '')"/>
      <arg name="reference_as_child" value="$(arg simulate)"/>
    </include>

    <node pkg="rviz" type="rviz" name="rviz" args="-d $(find livox_surveillance)/rviz/pipeline.rviz" if="$(arg gui)"/>
  </group>
</launch>
