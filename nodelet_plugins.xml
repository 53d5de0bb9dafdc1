<library path="lib/liblivox_surveillance_nodelets">
  <class name="livox_surveillance/FrameIntegrator" type="livox_surveillance::FrameIntegratorNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Cuts a Livox point stream into frames by each point's own time and projects them into a spherical range image.</description>
  </class>
  <class name="livox_surveillance/BackgroundSegmenter" type="livox_surveillance::BackgroundSegmenterNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Labels every point of each frame foreground or background against a per-pixel Mixture-of-Gaussians range model, with persistence of the model.</description>
  </class>
  <class name="livox_surveillance/LivoxSimulator" type="livox_surveillance::LivoxSimulatorNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Simulated Livox sensor (NRCS rosette or official pattern table) in a YAML scene: publishes livox/lidar as the driver does, with ground truth.</description>
  </class>
  <class name="livox_surveillance/BackgroundInterpolator" type="livox_surveillance::BackgroundInterpolatorNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Removes objects (remembered foreground, external detections) from the segmenter's dense background range image as polygons and fills the holes: a clean object-free background image, cloud and the polygons.</description>
  </class>
  <class name="livox_surveillance/Registration" type="livox_surveillance::RegistrationNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Registers the lidar: camera &lt;- lidar by EPnP and Ceres from 2D-3D correspondences, reference &lt;- lidar by ICP of the dense background; tf2, result, overlay image.</description>
  </class>
</library>
