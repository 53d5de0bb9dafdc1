# 2D-3D correspondences between a camera's image and a lidar: solve_pnp's YAML as a message.
# The camera's intrinsics and distortion come from its sensor_msgs/CameraInfo.
Header header                 # frame_id: the lidar frame the points are in
string camera_frame           # the camera whose pixels these are
Correspondence[] correspondences
