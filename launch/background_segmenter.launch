<launch>
  <!-- The MoG background segmenter, loaded into an existing nodelet manager. -->
  <arg name="manager" default="livox_manager" doc="Name of the nodelet manager to load into (resolved in this namespace)"/>
  <arg name="respawn" default="false" doc="Load this nodelet again when its loader exits, as it does when the manager dies (set with a respawning manager)"/>
  <arg name="sensor" default="avia" doc="Lattice preset (must match the frame integrator): avia, horizon, mid40, mid70, mid360, hap"/>
  <arg name="frames" default="frames" doc="Frame topic to segment (PointCloud2 from the frame integrator)"/>
  <arg name="integration_time" default="0.1" doc="Frame length of the integrator (s): the expected frame rate in /diagnostics"/>
  <arg name="model_path" default="" doc="File the background model is loaded from at start and saved to (empty: not persisted)"/>
  <arg name="autosave_interval" default="60.0" doc="Seconds between autosaves of the model (0: only on shutdown and on ~save_model)"/>
  <arg name="absorb_time" default="30.0" doc="Seconds after which a stopped object becomes background"/>
  <arg name="evidence_threshold" default="0.1" doc="Background evidence (1/m) below which a point is foreground"/>

  <node pkg="nodelet" type="nodelet" name="background_segmenter"
        args="load livox_surveillance/BackgroundSegmenter $(arg manager)" respawn="$(arg respawn)" output="screen">
    <remap from="frames" to="$(arg frames)"/>
    <param name="sensor" value="$(arg sensor)"/>
    <param name="integration_time" value="$(arg integration_time)"/>
    <param name="model_path" value="$(arg model_path)"/>
    <param name="autosave_interval" value="$(arg autosave_interval)"/>
    <param name="absorb_time" value="$(arg absorb_time)"/>
    <param name="evidence_threshold" value="$(arg evidence_threshold)"/>
  </node>
</launch>
