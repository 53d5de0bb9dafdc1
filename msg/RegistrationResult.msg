# One run of livox_surveillance/Registration (job 4). When ok is false the run was refused
# (message says why) and pose is the previous valid pose (identity if there was none).
Header header                 # stamp of the input registered; frame_id: the parent frame of pose
string child_frame_id         # the frame whose pose this is (the lidar)
string stage                  # "camera" (EPnP + Ceres, camera <- lidar), "reference" (ICP, reference <- lidar) or
                              # "monitor" (a mount check: the live frames <- the stored background)
string method                 # "epnp_ceres", or the cloud method: pyramid_ceres, point_to_plane, point_to_point
bool ok
string message
geometry_msgs/Pose pose       # child_frame_id in header.frame_id
float64[36] covariance        # row-major 6 x 6, tangent space: rotation (rad) then translation (m)
float64 rmse                  # px (stage camera) or m (stage reference)
float64 fitness               # share of the source within max_correspondence of the reference (stage reference)
uint32 inliers
uint32 inputs                 # correspondences (camera) or source points (reference)
uint32 iterations
float64 time                  # s of computation
time window_start             # stage monitor: stamp of the oldest frame registered (header.stamp: the newest)
