<launch>
  <!-- The simulated Livox sensor, loaded into an existing nodelet manager. Publishes what
       livox_ros_driver publishes (livox/lidar) plus ground truth; see docs/simulator.md. -->
  <arg name="manager" default="livox_manager" doc="Name of the nodelet manager to load into (resolved in this namespace)"/>
  <arg name="respawn" default="false" doc="Load this nodelet again when its loader exits, as it does when the manager dies (set with a respawning manager)"/>
  <arg name="scene" default="courtyard" doc="Shipped scene (courtyard, city_center, street) or path to a scene .yaml"/>
  <arg name="format" default="custom" doc="custom (livox_ros_driver/CustomMsg + livox/ground_truth) or pointcloud2 (with gt_label, gt_instance fields)"/>
  <arg name="seed" default="1" doc="Random seed: the same seed gives the same points"/>
  <arg name="publish_freq" default="10.0" doc="Packets per second, as the driver's publish_freq (Hz)"/>
  <arg name="speed" default="1.0" doc="Speed-up over real time (0.01 - 1000)"/>
  <arg name="publish_clock" default="false" doc="Publish /clock from scene time (set /use_sim_time true for the other nodes)"/>
  <arg name="duration" default="0.0" doc="Stop publishing after this many seconds of scene time (0: never)"/>
  <arg name="replay_period" default="0.0" doc="0: cast every packet; else cast only this many seconds (up to 120) and replay them in a loop, stamps moving on (a cheap load source for soak runs)"/>
  <arg name="scan_pattern" default="" doc="Official pattern table: a .csv, or .npy parts separated by spaces; empty: the built-in Avia rosette"/>
  <arg name="frame_id" default="livox_frame" doc="Sensor frame of the published points (the driver's livox_frame)"/>

  <arg name="knock_time" default="-1.0" doc="Scene time (s) at which the mount is knocked (the sensor turns by knock_yaw_deg); negative: never"/>
  <arg name="knock_yaw_deg" default="1.0" doc="Yaw of the knock, degrees about the vertical"/>
  <arg name="pixel_noise" default="1.0" doc="Camera: noise of the target pixels, px (1 sigma)"/>
  <arg name="wrong_matches" default="0.2" doc="Camera: share of target correspondences given a wrong pixel"/>
  <arg name="reference_noise" default="0.01" doc="Survey reference cloud: noise, m (1 sigma per axis)"/>

  <!-- Weather over the scene's weather: block (README "Weather"); negative: the scene's own. -->
  <arg name="rain_share" default="-1" doc="Weather: share of rays returning from rain drops at 0.5-15 m (0-0.9); negative: the scene's own"/>
  <arg name="rain_mm_h" default="-1" doc="Weather: rain intensity, mm/h (10: 2 % of the rays); negative: the scene's own"/>
  <arg name="snow_mm_h" default="-1" doc="Weather: snow intensity, mm/h water equivalent; negative: the scene's own"/>
  <arg name="flagged" default="-1" doc="Weather: share of weather returns the firmware flags in the tag (0.7 when the scene does not say); negative: the scene's own"/>
  <arg name="fog_visibility" default="-1" doc="Weather: fog of this visibility, m; negative: the scene's own"/>
  <arg name="fog_start" default="-1" doc="Weather: scene time (s) the fog sets in; negative: the scene's own"/>
  <arg name="dust_range" default="-1" doc="Weather: a dust burst (radius 2 m) this far along the sensor axis, 12-27 s, m; negative: the scene's own"/>
  <arg name="wind_amplitude" default="-1" doc="Weather: wind: every swaying part sways about this amplitude, m; negative: the scene's own"/>
  <arg name="wind_frequency" default="-1" doc="Weather: wind: ... at about this frequency, Hz (1 when the scene does not say); negative: the scene's own"/>
  <arg name="wind_gust" default="-1" doc="Weather: wind: relative amplitude increase in gusts; negative: the scene's own"/>
  <arg name="wind_scale" default="-1" doc="Weather: wind: every swaying part's own amplitude times this (instead of wind_amplitude); negative: the scene's own"/>
  <arg name="wind_frequency_scale" default="-1" doc="Weather: wind: with wind_scale, every part's own frequency times this; negative: the scene's own"/>
  <arg name="dual_return" default="false" doc="Weather: Avia dual-return mode (two returns per shot, tag bits 4-5)"/>

  <node pkg="nodelet" type="nodelet" name="livox_simulator" args="load livox_surveillance/LivoxSimulator $(arg manager)" respawn="$(arg respawn)"
        output="screen">
    <param name="scene" value="$(arg scene)"/>
    <param name="format" value="$(arg format)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="publish_freq" value="$(arg publish_freq)"/>
    <param name="speed" value="$(arg speed)"/>
    <param name="publish_clock" value="$(arg publish_clock)"/>
    <param name="duration" value="$(arg duration)"/>
    <param name="replay_period" value="$(arg replay_period)"/>
    <param name="scan_pattern" value="$(arg scan_pattern)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <param name="knock_time" value="$(arg knock_time)"/>
    <param name="knock_yaw_deg" value="$(arg knock_yaw_deg)"/>
    <param name="pixel_noise" value="$(arg pixel_noise)"/>
    <param name="wrong_matches" value="$(arg wrong_matches)"/>
    <param name="reference_noise" value="$(arg reference_noise)"/>
    <param name="rain_share" value="$(arg rain_share)"/>
    <param name="rain_mm_h" value="$(arg rain_mm_h)"/>
    <param name="snow_mm_h" value="$(arg snow_mm_h)"/>
    <param name="flagged" value="$(arg flagged)"/>
    <param name="fog_visibility" value="$(arg fog_visibility)"/>
    <param name="fog_start" value="$(arg fog_start)"/>
    <param name="dust_range" value="$(arg dust_range)"/>
    <param name="wind_amplitude" value="$(arg wind_amplitude)"/>
    <param name="wind_frequency" value="$(arg wind_frequency)"/>
    <param name="wind_gust" value="$(arg wind_gust)"/>
    <param name="wind_scale" value="$(arg wind_scale)"/>
    <param name="wind_frequency_scale" value="$(arg wind_frequency_scale)"/>
    <param name="dual_return" value="$(arg dual_return)"/>
  </node>
</launch>
