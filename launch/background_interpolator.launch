<launch>
  <!-- The background interpolator (job 3), loaded into an existing nodelet manager after the segmenter:
       objects removed from the segmenter's dense background image as polygons, holes filled. -->
  <arg name="manager" default="livox_manager" doc="Name of the nodelet manager to load into (resolved in this namespace)"/>
  <arg name="respawn" default="false" doc="Load this nodelet again when its loader exits, as it does when the manager dies (set with a respawning manager)"/>
  <arg name="sensor" default="avia" doc="Lattice preset (must match the segmenter): avia, horizon, mid40, mid70, mid360, hap"/>
  <arg name="background_image" default="background_image" doc="The segmenter's dense background range image (32FC1)"/>
  <arg name="labeled" default="labeled" doc="The segmenter's labelled frames (their foreground feeds the object memory)"/>
  <arg name="method" default="border_vote" doc="Hole fill: border_vote, binning_mode, bounding_box, bounding_box_binning, telea, ns, nearest"/>
  <arg name="object_memory" default="300.0" doc="Seconds a pixel stays an object after it was last foreground"/>
  <arg name="publish_rate" default="1.0" doc="Updates per second of the interpolated outputs (only while someone listens)"/>

  <node pkg="nodelet" type="nodelet" name="background_interpolator"
        args="load livox_surveillance/BackgroundInterpolator $(arg manager)" respawn="$(arg respawn)" output="screen">
    <remap from="background_image" to="$(arg background_image)"/>
    <remap from="labeled" to="$(arg labeled)"/>
    <param name="sensor" value="$(arg sensor)"/>
    <param name="method" value="$(arg method)"/>
    <param name="object_memory" value="$(arg object_memory)"/>
    <param name="publish_rate" value="$(arg publish_rate)"/>
  </node>
</launch>
