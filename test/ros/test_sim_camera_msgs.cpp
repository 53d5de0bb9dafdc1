// The simulator's registration messages and the registration's readers of them: CameraInfo and
// Correspondences round trips, the reference cloud, bad input.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "livox_surveillance/ros/registration_ros.h"
#include "livox_surveillance/ros/sim_camera_ros.h"

using namespace livox_surveillance;

TEST(SimCameraMsgs, CameraInfoRoundTrip)
{
  SceneCamera c;
  std_msgs::Header h;
  h.frame_id = "camera";
  const sensor_msgs::CameraInfo info = toCameraInfo(c, h);
  EXPECT_EQ(info.width, 1280u);
  EXPECT_EQ(info.height, 720u);
  EXPECT_EQ(info.distortion_model, "plumb_bob");
  CameraIntrinsics cam;
  std::string error;
  ASSERT_TRUE(cameraFromMsg(info, &cam, &error)) << error;
  EXPECT_TRUE(cam.K.isApprox(sceneIntrinsics(c).K));
  EXPECT_EQ(cam.distortion, c.distortion);
  EXPECT_DOUBLE_EQ(info.P[0], c.fx);
  EXPECT_DOUBLE_EQ(info.P[6], c.cy);
}

TEST(SimCameraMsgs, CorrespondencesRoundTripAndBadInput)
{
  std::vector<Correspondence2D3D> corr(3);
  for (int i = 0; i < 3; ++i)
  {
    corr[i].pixel = Eigen::Vector2d(100 + i, 200 - i);
    corr[i].point = Eigen::Vector3d(5 + i, -1, 0.5 * i);
  }
  std_msgs::Header h;
  h.frame_id = "livox_frame";
  CorrespondencesPtr msg = toCorrespondencesMsg(corr, h, "camera");
  EXPECT_EQ(msg->camera_frame, "camera");
  std::vector<Correspondence2D3D> back;
  std::string error;
  ASSERT_TRUE(correspondencesFromMsg(*msg, &back, &error)) << error;
  ASSERT_EQ(back.size(), 3u);
  for (int i = 0; i < 3; ++i)
  {
    EXPECT_EQ(back[i].pixel, corr[i].pixel);
    EXPECT_EQ(back[i].point, corr[i].point);
  }
  msg->correspondences[1].u = INFINITY;
  EXPECT_FALSE(correspondencesFromMsg(*msg, &back, &error));
  EXPECT_NE(error.find("correspondence 1 holds a non-finite value"), std::string::npos) << error;
  EXPECT_EQ(back.size(), 3u) << "a refused message leaves the output as it was";
  msg->correspondences.resize(100001);
  EXPECT_FALSE(correspondencesFromMsg(*msg, &back, &error));
  EXPECT_NE(error.find("at most 100000"), std::string::npos) << error;
  Correspondences empty;
  EXPECT_TRUE(correspondencesFromMsg(empty, &back, &error));
  EXPECT_TRUE(back.empty());
}

TEST(SimCameraMsgs, ReferenceCloudReadsBack)
{
  Cloud c;
  for (int i = 0; i < 50; ++i)
    c.push_back(pcl::PointXYZ(i, 0.5f * i, -1.f));
  std_msgs::Header h;
  h.frame_id = "site";
  const sensor_msgs::PointCloud2Ptr m = toXyzCloudMsg(c, h);
  EXPECT_EQ(m->header.frame_id, "site");
  Cloud back;
  std::string error;
  ASSERT_TRUE(cloudFromMsg(*m, &back, &error)) << error;
  ASSERT_EQ(back.size(), c.size());
  EXPECT_FLOAT_EQ(back[49].y, 24.5f);
  // Truncated data: refused by the reader, named.
  m->data.resize(m->data.size() - 5);
  EXPECT_FALSE(cloudFromMsg(*m, &back, &error));
  EXPECT_FALSE(error.empty());
}
