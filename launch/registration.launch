<launch>
  <!-- The registration (job 4), loaded into an existing nodelet manager: camera <- lidar from
       2D-3D correspondences, reference <- lidar by ICP of the segmenter's dense background. -->
  <arg name="manager" default="livox_manager" doc="Name of the nodelet manager to load into (resolved in this namespace)"/>
  <arg name="respawn" default="false" doc="Load this nodelet again when its loader exits, as it does when the manager dies (set with a respawning manager)"/>
  <arg name="correspondences_file" default="" doc="solve_pnp's YAML (camera_matrix, distortion, correspondences [u, v, x, y, z]); empty: no camera stage"/>
  <arg name="reference_file" default="" doc="PCD of the reference cloud (site survey, map) in reference_frame; empty: no reference stage"/>
  <arg name="reference_frame" default="site" doc="tf2 frame of the reference cloud (parent of the lidar)"/>
  <arg name="camera_frame" default="camera" doc="tf2 frame of the camera (parent of the lidar)"/>
  <arg name="lidar_frame" default="" doc="Frame the background cloud must be in (empty: the first cloud's frame)"/>
  <arg name="background_cloud" default="background_cloud" doc="Dense static background to register (the segmenter's background_cloud)"/>
  <arg name="camera_info" default="camera_info" doc="sensor_msgs/CameraInfo of the camera (overrides the YAML's camera)"/>
  <arg name="image" default="image" doc="Camera image the overlay is drawn on"/>
  <arg name="monitor_interval" default="10.0" doc="Seconds between mount checks of the background against the stored one (0: off)"/>
  <arg name="monitor_window" default="1.0" doc="Seconds of live frames accumulated for one mount check (0: the newest frame alone)"/>
  <arg name="monitor_voxel" default="0.1" doc="Finest voxel (m) of a mount check's pyramid (the fine stage goes down to 0.05 m)"/>
  <arg name="reset_service" default="" doc="std_srvs/Trigger called when the mount moved, e.g. background_segmenter/reset_model (empty: none)"/>
  <arg name="correspondences" default="correspondences" doc="livox_surveillance/Correspondences topic (e.g. the simulator's camera/correspondences)"/>
  <arg name="reference_cloud" default="reference_cloud" doc="Latched PointCloud2 of the reference in reference_frame (e.g. the simulator's survey)"/>
  <arg name="monitor_cloud" default="frames" doc="Live cloud the mount monitor registers against the stored background (the integrator's frames)"/>
  <arg name="camera_pose_frame" default="" doc="tf frame of the camera's surveyed pose in reference_frame: the fine stage then starts from reference &lt;- camera &lt;- lidar (empty: ~initial_transform)"/>
  <arg name="reference_as_child" default="false" doc="Publish lidar -> reference (for a lidar frame that already has a tf parent, e.g. the simulator's world)"/>
  <arg name="method" default="pyramid_ceres" doc="Cloud method: pyramid_ceres (default), point_to_plane or point_to_point (PCL)"/>

  <node pkg="nodelet" type="nodelet" name="registration"
        args="load livox_surveillance/Registration $(arg manager)" respawn="$(arg respawn)" output="screen">
    <remap from="background_cloud" to="$(arg background_cloud)"/>
    <remap from="camera_info" to="$(arg camera_info)"/>
    <remap from="image" to="$(arg image)"/>
    <remap from="correspondences" to="$(arg correspondences)"/>
    <remap from="reference_cloud" to="$(arg reference_cloud)"/>
    <remap from="monitor_cloud" to="$(arg monitor_cloud)"/>
    <param name="correspondences_file" value="$(arg correspondences_file)"/>
    <param name="reference_file" value="$(arg reference_file)"/>
    <param name="reference_frame" value="$(arg reference_frame)"/>
    <param name="camera_frame" value="$(arg camera_frame)"/>
    <param name="lidar_frame" value="$(arg lidar_frame)"/>
    <param name="method" value="$(arg method)"/>
    <param name="monitor_interval" value="$(arg monitor_interval)"/>
    <param name="monitor_window" value="$(arg monitor_window)"/>
    <param name="monitor_voxel" value="$(arg monitor_voxel)"/>
    <param name="reset_service" value="$(arg reset_service)"/>
    <param name="camera_pose_frame" value="$(arg camera_pose_frame)"/>
    <param name="reference_as_child" value="$(arg reference_as_child)"/>
  </node>
</launch>
