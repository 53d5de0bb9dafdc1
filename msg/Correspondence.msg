# One 2D-3D correspondence: an image pixel and the lidar point seen there.
float64 u                     # pixel column (OpenCV convention: the centre of the first pixel is 0)
float64 v                     # pixel row
geometry_msgs/Point point     # lidar point in the frame of the Correspondences header, metres
