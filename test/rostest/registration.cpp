// livox_surveillance/Registration under a real master: results, tf2, ~register, overlay, refused input.
#include <cstring>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>

#include "../core/synthetic_site.h"
#include "../core/temp_dir.h"
#include "livox_surveillance/Correspondences.h"
#include "livox_surveillance/RegistrationResult.h"
#include "livox_surveillance/registration.h"
#include "ros_test_utils.h"

using namespace livox_surveillance;
using namespace livox_surveillance_test;

namespace
{
Eigen::Isometry3d cameraTruth()
{
  Eigen::Matrix3d axes;
  axes << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d(1, 0.5, 0.2).normalized()).toRotationMatrix() * axes;
  t.translation() = Eigen::Vector3d(0.03, 0.04, 0.4);
  return t;
}

Eigen::Isometry3d siteTruth()  // site <- lidar
{
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.04, Eigen::Vector3d(0.1, 0.1, 1).normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.3, -0.2, 0.1);
  return t;
}

sensor_msgs::PointCloud2 toMsg(const Cloud& c, const std::string& frame)
{
  sensor_msgs::PointCloud2 m;
  m.header.frame_id = frame;
  m.header.stamp = ros::Time::now();
  m.height = 1;
  m.width = c.size();
  m.point_step = 12;
  m.row_step = 12 * c.size();
  for (const char* name : {"x", "y", "z"})
  {
    sensor_msgs::PointField f;
    f.name = name;
    f.offset = 4 * m.fields.size();
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    m.fields.push_back(f);
  }
  m.data.resize(m.row_step);
  for (size_t i = 0; i < c.size(); ++i)
    std::memcpy(&m.data[12 * i], &c[i], 12);
  return m;
}

struct Fixture : testing::Test
{
  static void SetUpTestSuite()
  {
    dir.reset(new TempDir("registration_rostest"));
    // Reference: the site in its own frame; correspondences: 60 exact ones for the camera truth.
    std::ofstream pcd(dir->file("reference.pcd"));
    const Cloud ref = site(30000, 1, Eigen::Isometry3d::Identity());
    pcd << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << ref.size()
        << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << ref.size() << "\nDATA ascii\n";
    for (const auto& p : ref)
      pcd << p.x << " " << p.y << " " << p.z << "\n";
    pcd.close();
    CameraIntrinsics cam;
    cam.K << 950, 0, 640, 0, 950, 360, 0, 0, 1;
    cam.distortion = {-0.1, 0.05, 0, 0};
    const PinholeParams pin(cam);
    std::ofstream y(dir->file("corr.yaml"));
    y << "camera_matrix: [950, 0, 640, 0, 950, 360, 0, 0, 1]\ndistortion: [-0.1, 0.05, 0, 0]\ncorrespondences:\n";
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> r(4, 30), a(-0.5, 0.5), e(-0.2, 0.2);
    for (int n = 0; n < 60;)
    {
      const double rr = r(rng), aa = a(rng), ee = e(rng);
      const Eigen::Vector3d p(rr * std::cos(aa), rr * std::sin(aa), rr * std::sin(ee));
      Eigen::Vector2d px;
      if (!pin.project(cameraTruth() * p, &px))
        continue;
      y << "  - [" << px.x() << ", " << px.y() << ", " << p.x() << ", " << p.y() << ", " << p.z() << "]\n";
      ++n;
    }
    y.close();
    ros::param::set("/registration/reference_file", dir->file("reference.pcd"));
    ros::param::set("/registration/correspondences_file", dir->file("corr.yaml"));
    ros::param::set("/registration/reference_frame", "site");
    ros::param::set("/registration/camera_frame", "camera");
    ros::param::set("/registration/monitor_interval", 1.0);
  }
  static void TearDownTestSuite() { dir.reset(); }
  static std::unique_ptr<TempDir> dir;
};
std::unique_ptr<TempDir> Fixture::dir;

double rotErr(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double* trans)
{
  double rot = 0;
  poseError(a, b, &rot, trans);
  return rot;
}
}  // namespace

TEST_F(Fixture, RegistersPublishesTfServesAndRefusesBadInput)
{
  ros::NodeHandle nh;
  std::vector<RegistrationResult> results;
  std::mutex m;
  ros::Subscriber sub = nh.subscribe<RegistrationResult>("/registration_result", 20, [&](const RegistrationResult::ConstPtr& r) {
    std::lock_guard<std::mutex> lock(m);
    results.push_back(*r);
  });
  auto count = [&](const std::string& stage, bool ok) {
    std::lock_guard<std::mutex> lock(m);
    return std::count_if(results.begin(), results.end(),
                         [&](const RegistrationResult& r) { return r.stage == stage && r.ok == ok; });
  };
  ASSERT_TRUE(ros::service::waitForService("/manager/load_nodelet", ros::Duration(20.0)));
  ASSERT_TRUE(loadNodelet("/manager", "/registration", "livox_surveillance/Registration"));
  // The camera stage runs at start (the result is latched).
  ASSERT_TRUE(waitFor([&] { return count("camera", true) > 0; }, 20.0));

  ros::Publisher cloud_pub = nh.advertise<sensor_msgs::PointCloud2>("/background_cloud", 2, true);
  ASSERT_TRUE(waitFor([&] { return cloud_pub.getNumSubscribers() > 0; }, 10.0));
  const Cloud lidar_view = site(20000, 2, siteTruth().inverse());  // site points seen from the lidar
  cloud_pub.publish(toMsg(lidar_view, "livox_frame"));
  ASSERT_TRUE(waitFor([&] { return count("reference", true) > 0; }, 30.0));
  RegistrationResult ref;
  {
    std::lock_guard<std::mutex> lock(m);
    for (const auto& r : results)
      if (r.stage == "reference" && r.ok)
        ref = r;
  }
  EXPECT_EQ(ref.header.frame_id, "site");
  EXPECT_EQ(ref.child_frame_id, "livox_frame");
  Eigen::Isometry3d pose;
  tf2::fromMsg(ref.pose, pose);
  double trans = 0;
  EXPECT_LT(rotErr(pose, siteTruth(), &trans), 0.1);
  EXPECT_LT(trans, 0.01);
  EXPECT_GT(ref.fitness, 0.9);
  EXPECT_GT(ref.covariance[0], 0.0);

  // Mount monitor, unmoved: two periods pass without an alarm.
  int events = 0;
  std::string event_text;
  ros::Subscriber ev = nh.subscribe<RegistrationResult>("/mount_event", 5, [&](const RegistrationResult::ConstPtr& e) {
    ++events;
    event_text = e->message;
  });
  ros::WallTime t_end = ros::WallTime::now() + ros::WallDuration(2.5);
  waitFor([&] { return ros::WallTime::now() > t_end; }, 5.0);
  EXPECT_EQ(events, 0) << event_text;

  // tf2: site -> livox_frame and camera -> livox_frame.
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  ASSERT_TRUE(waitFor([&] { return buffer.canTransform("site", "livox_frame", ros::Time(0)); }, 10.0));
  const Eigen::Isometry3d site_tf = tf2::transformToEigen(buffer.lookupTransform("site", "livox_frame", ros::Time(0)));
  EXPECT_LT(rotErr(site_tf, siteTruth(), &trans), 0.1);
  EXPECT_LT(trans, 0.01);
  ASSERT_TRUE(waitFor([&] { return buffer.canTransform("camera", "livox_frame", ros::Time(0)); }, 10.0));
  const Eigen::Isometry3d cam_tf = tf2::transformToEigen(buffer.lookupTransform("camera", "livox_frame", ros::Time(0)));
  EXPECT_LT(rotErr(cam_tf, cameraTruth(), &trans), 0.01);
  EXPECT_LT(trans, 0.001);

  // ~register on a NaN-only cloud: refused with a message, the previous transform kept.
  Cloud nan;
  for (int i = 0; i < 500; ++i)
    nan.push_back(pcl::PointXYZ(NAN, NAN, NAN));
  cloud_pub.publish(toMsg(nan, "livox_frame"));
  ros::WallDuration(0.5).sleep();
  std_srvs::Trigger srv;
  ASSERT_TRUE(ros::service::call("/registration/register", srv));
  EXPECT_FALSE(srv.response.success);
  EXPECT_NE(srv.response.message.find("0 finite points"), std::string::npos) << srv.response.message;
  ASSERT_TRUE(waitFor([&] { return count("reference", false) > 0; }, 10.0));
  {
    std::lock_guard<std::mutex> lock(m);
    Eigen::Isometry3d kept;
    tf2::fromMsg(results.back().pose, kept);
    EXPECT_TRUE(kept.isApprox(pose, 1e-9)) << "a refused run must report the previous transform";
  }
  // A cloud in another frame than the first: refused, named.
  const size_t before = count("reference", false);
  cloud_pub.publish(toMsg(lidar_view, "other_frame"));
  ASSERT_TRUE(waitFor([&] { return static_cast<size_t>(count("reference", false)) > before; }, 10.0));
  {
    std::lock_guard<std::mutex> lock(m);
    EXPECT_NE(results.back().message.find("other_frame"), std::string::npos) << results.back().message;
  }
  // ~register on the good cloud again succeeds.
  cloud_pub.publish(toMsg(lidar_view, "livox_frame"));
  ros::WallDuration(0.5).sleep();
  ASSERT_TRUE(ros::service::call("/registration/register", srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;

  // A CameraInfo that is not a camera is ignored (the camera pose stays); the overlay is drawn.
  ros::Publisher info_pub = nh.advertise<sensor_msgs::CameraInfo>("/camera_info", 2, true);
  sensor_msgs::CameraInfo bad_info;
  bad_info.K = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  info_pub.publish(bad_info);
  ros::Publisher image_pub = nh.advertise<sensor_msgs::Image>("/image", 2);
  int overlays = 0;
  ros::Subscriber ov = nh.subscribe<sensor_msgs::Image>("/overlay", 2, [&](const sensor_msgs::Image::ConstPtr& img) {
    if (img->width == 1280 && img->height == 720)
      ++overlays;
  });
  ASSERT_TRUE(waitFor([&] { return image_pub.getNumSubscribers() > 0 && ov.getNumPublishers() > 0; }, 10.0));
  sensor_msgs::Image img;
  img.width = 1280;
  img.height = 720;
  img.encoding = "bgr8";
  img.step = 3 * 1280;
  img.data.assign(img.step * img.height, 0);
  EXPECT_TRUE(waitFor([&] {
    image_pub.publish(img);
    return overlays > 0;
  }, 10.0));
  // A knock: the lidar yaws by 1 deg. The alarm comes within one period (plus the registration).
  Eigen::Isometry3d knock = Eigen::Isometry3d::Identity();
  knock.linear() = Eigen::AngleAxisd(M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  cloud_pub.publish(toMsg(site(20000, 2, (siteTruth() * knock).inverse()), "livox_frame"));
  EXPECT_TRUE(waitFor([&] { return events > 0; }, 3.0));
  EXPECT_NE(event_text.find("mount moved: rotation 1.0"), std::string::npos) << event_text;
  std::printf("mount event: %s\n", event_text.c_str());
  // ~register accepts the new mount: the stored background is replaced and the alarm cleared.
  ASSERT_TRUE(ros::service::call("/registration/register", srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  cloud_pub.publish(toMsg(lidar_view, "livox_frame"));

  // A broken image (wrong encoding) does not stop the nodelet.
  img.encoding = "no_such_encoding";
  image_pub.publish(img);
  ros::WallDuration(0.3).sleep();
  ASSERT_TRUE(ros::service::call("/registration/register", srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
}


// Live inputs: correspondences and CameraInfo from topics, the reference from a latched topic
// (refused in another frame than declared, the previous transform kept), the fine stage started
// from the coarse chain reference <- camera <- lidar (~reference_from_camera).
TEST_F(Fixture, LiveInputsAndTheCoarseChain)
{
  ros::NodeHandle nh("/live");
  std::vector<RegistrationResult> results;
  std::mutex m;
  ros::Subscriber sub = nh.subscribe<RegistrationResult>("registration_result", 20, [&](const RegistrationResult::ConstPtr& r) {
    std::lock_guard<std::mutex> lock(m);
    results.push_back(*r);
  });
  auto last = [&](const std::string& stage, bool ok, RegistrationResult* out) {
    std::lock_guard<std::mutex> lock(m);
    int n = 0;
    for (const auto& r : results)
      if (r.stage == stage && r.ok == ok)
      {
        *out = r;
        ++n;
      }
    return n;
  };
  const Eigen::Isometry3d site_from_camera = siteTruth() * cameraTruth().inverse();
  std::vector<double> chain;
  for (int i = 0; i < 16; ++i)
    chain.push_back(site_from_camera.matrix()(i / 4, i % 4));
  ros::param::set("/live/registration/reference_from_camera", chain);
  ros::param::set("/live/registration/monitor_interval", 0.0);
  ASSERT_TRUE(ros::service::waitForService("/manager/load_nodelet", ros::Duration(20.0)));
  ASSERT_TRUE(loadNodelet("/manager", "/live/registration", "livox_surveillance/Registration"));

  // Camera: CameraInfo + correspondences on topics.
  ros::Publisher info_pub = nh.advertise<sensor_msgs::CameraInfo>("camera_info", 1, true);
  ros::Publisher corr_pub = nh.advertise<Correspondences>("correspondences", 1, true);
  sensor_msgs::CameraInfo info;
  info.distortion_model = "plumb_bob";
  info.K = {950, 0, 640, 0, 950, 360, 0, 0, 1};
  info.D = {-0.1, 0.05, 0, 0};
  info_pub.publish(info);
  const CorrespondenceFile file = loadCorrespondences(dir->file("corr.yaml"));
  Correspondences corr;
  corr.header.frame_id = "livox_frame";
  for (const Correspondence2D3D& c : file.correspondences)
  {
    Correspondence k;
    k.u = c.pixel.x();
    k.v = c.pixel.y();
    k.point.x = c.point.x();
    k.point.y = c.point.y();
    k.point.z = c.point.z();
    corr.correspondences.push_back(k);
  }
  ASSERT_TRUE(waitFor([&] { return corr_pub.getNumSubscribers() > 0 && info_pub.getNumSubscribers() > 0; }, 10.0));
  corr_pub.publish(corr);
  RegistrationResult cam;
  ASSERT_TRUE(waitFor([&] { return last("camera", true, &cam) > 0; }, 20.0));
  Eigen::Isometry3d pose;
  tf2::fromMsg(cam.pose, pose);
  double trans = 0;
  EXPECT_LT(rotErr(pose, cameraTruth(), &trans), 0.01);
  EXPECT_LT(trans, 0.001);

  // Correspondences with a NaN: refused, named, the camera pose kept.
  Correspondences bad = corr;
  bad.correspondences[3].point.y = NAN;
  corr_pub.publish(bad);
  RegistrationResult refused;
  ASSERT_TRUE(waitFor([&] { return last("camera", false, &refused) > 0; }, 10.0));
  EXPECT_NE(refused.message.find("correspondence 3 holds a non-finite value"), std::string::npos) << refused.message;
  Eigen::Isometry3d kept;
  tf2::fromMsg(refused.pose, kept);
  EXPECT_TRUE(kept.isApprox(pose, 1e-9));

  // Reference in another frame than declared: refused, named.
  ros::Publisher ref_pub = nh.advertise<sensor_msgs::PointCloud2>("reference_cloud", 1, true);
  ros::Publisher cloud_pub = nh.advertise<sensor_msgs::PointCloud2>("background_cloud", 2, true);
  ASSERT_TRUE(waitFor([&] { return ref_pub.getNumSubscribers() > 0 && cloud_pub.getNumSubscribers() > 0; }, 10.0));
  const Cloud reference = site(30000, 1, Eigen::Isometry3d::Identity());
  ref_pub.publish(toMsg(reference, "map"));
  RegistrationResult ref;
  ASSERT_TRUE(waitFor([&] { return last("reference", false, &ref) > 0; }, 10.0));
  EXPECT_NE(ref.message.find("reference_cloud in frame 'map', declared 'site'"), std::string::npos) << ref.message;
  EXPECT_NE(ref.message.find("previous reference and transform kept"), std::string::npos) << ref.message;

  // The right frame: registered from the coarse chain on the next background cloud.
  ref_pub.publish(toMsg(reference, "site"));
  ros::WallDuration(0.5).sleep();
  cloud_pub.publish(toMsg(site(20000, 2, siteTruth().inverse()), "livox_frame"));
  ASSERT_TRUE(waitFor([&] { return last("reference", true, &ref) > 0; }, 30.0));
  tf2::fromMsg(ref.pose, pose);
  EXPECT_LT(rotErr(pose, siteTruth(), &trans), 0.1);
  EXPECT_LT(trans, 0.01);

  // Another reference in the wrong frame, and one too small: refused, the transform kept.
  const int refused_before = last("reference", false, &refused);
  ref_pub.publish(toMsg(reference, "other"));
  ASSERT_TRUE(waitFor([&] { return last("reference", false, &refused) > refused_before; }, 10.0));
  tf2::fromMsg(refused.pose, kept);
  EXPECT_TRUE(kept.isApprox(pose, 1e-9)) << "a refused reference must keep the previous transform";
  Cloud tiny;
  for (int i = 0; i < 5; ++i)
    tiny.push_back(pcl::PointXYZ(i, 1, 2));
  ref_pub.publish(toMsg(tiny, "site"));
  ASSERT_TRUE(waitFor([&] { return last("reference", false, &refused) > refused_before + 1; }, 10.0));
  EXPECT_NE(refused.message.find("5 finite points"), std::string::npos) << refused.message;
}

// Bad static parameters: a FATAL message naming the file or parameter; the manager keeps running.
TEST(RegistrationBadParameters, FatalNamesTheProblem)
{
  ros::NodeHandle nh;
  RosoutLog log(nh);
  ASSERT_TRUE(ros::service::waitForService("/manager/load_nodelet", ros::Duration(20.0)));
  ASSERT_TRUE(waitFor([&] { return log.connected(); }, 20.0));
  ros::param::set("/registration_bad_corr/correspondences_file", "/nonexistent/corr.yaml");
  ASSERT_TRUE(loadNodelet("/manager", "/registration_bad_corr", "livox_surveillance/Registration"));
  EXPECT_TRUE(log.waitFor("/nonexistent/corr.yaml: cannot open", rosgraph_msgs::Log::FATAL, 10.0)) << log.dump();
  ros::param::set("/registration_bad_interval/monitor_interval", -1.0);
  ASSERT_TRUE(loadNodelet("/manager", "/registration_bad_interval", "livox_surveillance/Registration"));
  EXPECT_TRUE(log.waitFor("monitor_interval", rosgraph_msgs::Log::FATAL, 10.0)) << log.dump();
  ros::param::set("/registration_bad_window/monitor_window", -1.0);
  ASSERT_TRUE(loadNodelet("/manager", "/registration_bad_window", "livox_surveillance/Registration"));
  EXPECT_TRUE(log.waitFor("monitor_window: in [0, 10] s", rosgraph_msgs::Log::FATAL, 10.0)) << log.dump();
  ros::param::set("/registration_bad_voxel/monitor_voxel", 0.0);
  ASSERT_TRUE(loadNodelet("/manager", "/registration_bad_voxel", "livox_surveillance/Registration"));
  EXPECT_TRUE(log.waitFor("monitor_voxel: in [0.01, 1] m", rosgraph_msgs::Log::FATAL, 10.0)) << log.dump();
  ros::param::set("/registration_bad_init/initial_transform", std::vector<double>{1, 2, 3});
  ASSERT_TRUE(loadNodelet("/manager", "/registration_bad_init", "livox_surveillance/Registration"));
  EXPECT_TRUE(log.waitFor("initial_transform: 16 numbers, got 3", rosgraph_msgs::Log::FATAL, 10.0)) << log.dump();
  ros::param::set("/registration_bad_chain/reference_from_camera", std::vector<double>{1, 0, 0, 0, 0, 1});
  ASSERT_TRUE(loadNodelet("/manager", "/registration_bad_chain", "livox_surveillance/Registration"));
  EXPECT_TRUE(log.waitFor("reference_from_camera: 16 numbers, got 6", rosgraph_msgs::Log::FATAL, 10.0)) << log.dump();
  std::vector<double> skew(16, 0.0);
  skew[0] = skew[5] = skew[10] = skew[15] = 1.0;
  skew[1] = 0.5;
  ros::param::set("/registration_bad_rigid/reference_from_camera", skew);
  ASSERT_TRUE(loadNodelet("/manager", "/registration_bad_rigid", "livox_surveillance/Registration"));
  EXPECT_TRUE(log.waitFor("reference_from_camera: not a rigid transform", rosgraph_msgs::Log::FATAL, 10.0)) << log.dump();
  std::vector<double> eye(16, 0.0);
  eye[0] = eye[5] = eye[10] = eye[15] = 1.0;
  ros::param::set("/registration_bad_both/reference_from_camera", eye);
  ros::param::set("/registration_bad_both/camera_pose_frame", "camera_surveyed");
  ASSERT_TRUE(loadNodelet("/manager", "/registration_bad_both", "livox_surveillance/Registration"));
  EXPECT_TRUE(log.waitFor("one way, not both", rosgraph_msgs::Log::FATAL, 10.0)) << log.dump();
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "registration_test");
  return RUN_ALL_TESTS();
}
