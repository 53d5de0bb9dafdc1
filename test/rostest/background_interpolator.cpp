// rostest of the BackgroundInterpolator nodelet: lazy subscription, outputs, detections (tf2), malformed input.
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TransformStamped.h>
#include <ros/master.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include "livox_surveillance/InterpolatorStats.h"
#include "livox_surveillance/PixelBoxArray.h"
#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/spherical_projection.h"
#include "ros_test_utils.h"

using namespace livox_surveillance;
using livox_surveillance_test::waitFor;

namespace
{
template <typename M>
struct Latest
{
  std::mutex m;
  boost::shared_ptr<const M> last;
  size_t count = 0;
  void cb(const boost::shared_ptr<const M>& msg)
  {
    std::lock_guard<std::mutex> l(m);
    last = msg, ++count;
  }
  size_t n()
  {
    std::lock_guard<std::mutex> l(m);
    return count;
  }
  boost::shared_ptr<const M> get()
  {
    std::lock_guard<std::mutex> l(m);
    return last;
  }
};

const SphericalProjection kProj(latticePreset("mid40"));

// A wall at 20 m with an object at 5 m in a 30 x 40 px block around the centre.
sensor_msgs::ImagePtr backgroundImage()
{
  cv::Mat img(kProj.height(), kProj.width(), CV_32F, cv::Scalar(20.f));
  img(cv::Rect(150, 140, 30, 40)).setTo(5.f);
  std_msgs::Header h;
  h.frame_id = "livox";
  return toImageMsg(img, h);
}

// A labelled frame whose points at the object's pixels are foreground.
sensor_msgs::PointCloud2Ptr labeledFrame(double t, bool with_label = true, uint8_t label_type = kUint8)
{
  PointBuffer b;
  b.layout.append("x", kFloat32);
  b.layout.append("y", kFloat32);
  b.layout.append("z", kFloat32);
  if (with_label)
    b.layout.append("label", label_type);
  for (int y = 140; y < 180; ++y)
    for (int x = 150; x < 180; ++x)
    {
      const Eigen::Vector3f p = (kProj.pixelDirection(x, y) * 5.0).cast<float>();
      const size_t at = b.data.size();
      b.data.resize(at + b.layout.point_step, 0);
      std::memcpy(b.data.data() + at, p.data(), 12);
      if (with_label)
        b.data[at + 12] = 1;
    }
  std_msgs::Header h;
  h.stamp = ros::Time(1000.0 + t);
  h.frame_id = "livox";
  return toCloudMsg(std::move(b), h);
}

// The interpolator's latest diagnostics values.
struct Diagnostics
{
  std::mutex m;
  std::map<std::string, std::string> values;
  size_t arrays = 0;
  ros::Subscriber sub;
  explicit Diagnostics(ros::NodeHandle& nh)
  {
    sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
        "/diagnostics", 20, [this](const diagnostic_msgs::DiagnosticArrayConstPtr& a) {
          std::lock_guard<std::mutex> lock(m);
          for (const auto& st : a->status)
            if (st.name.find("background interpolator") != std::string::npos)
            {
              for (const auto& kv : st.values)
                values[kv.key] = kv.value;
              ++arrays;
            }
        });
  }
  // -1 until the key was seen.
  long long get(const std::string& key)
  {
    std::lock_guard<std::mutex> lock(m);
    auto it = values.find(key);
    return it == values.end() ? -1 : std::stoll(it->second);
  }
  size_t seen()
  {
    std::lock_guard<std::mutex> lock(m);
    return arrays;
  }
};

bool advertised(const std::string& topic)
{
  ros::master::V_TopicInfo topics;
  ros::master::getTopics(topics);
  for (const auto& t : topics)
    if (t.name == topic)
      return true;
  return false;
}

class InterpolatorNodelet : public testing::Test
{
protected:
  void SetUp() override
  {
    image_pub_ = nh_.advertise<sensor_msgs::Image>("background_image", 5);
    labeled_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("labeled", 5);
    boxes_pub_ = nh_.advertise<PixelBoxArray>("detections/boxes", 5);
    markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("detections/markers", 5);
    out_sub_ = nh_.subscribe("interpolated/background_image", 5, &Latest<sensor_msgs::Image>::cb, &out_);
    cloud_sub_ = nh_.subscribe("interpolated/background_cloud", 5, &Latest<sensor_msgs::PointCloud2>::cb, &cloud_);
    poly_sub_ = nh_.subscribe("interpolated/polygons", 5, &Latest<visualization_msgs::MarkerArray>::cb, &poly_);
    stats_sub_ = nh_.subscribe("interpolated/stats", 5, &Latest<InterpolatorStats>::cb, &stats_);
    ASSERT_TRUE(waitFor([&] {
      return labeled_pub_.getNumSubscribers() > 0 && image_pub_.getNumSubscribers() > 0 &&
             out_sub_.getNumPublishers() > 0;
    }, 20.0)) << "the interpolator nodelet did not come up";
  }

  // Feeds good input until a new output image arrives.
  bool feedUntilOutput(double seconds = 10.0)
  {
    const size_t before = out_.n();
    return waitFor([&] {
      labeled_pub_.publish(labeledFrame(t_ += 0.1));
      image_pub_.publish(backgroundImage());
      ros::WallDuration(0.05).sleep();
      return out_.n() > before;
    }, seconds);
  }

  // Feeds good input until an update has removed the remembered object (min_hits frames).
  bool feedUntilRemoved(double seconds = 15.0)
  {
    return waitFor([&] {
      labeled_pub_.publish(labeledFrame(t_ += 0.1));
      image_pub_.publish(backgroundImage());
      ros::WallDuration(0.05).sleep();
      const auto s = stats_.get();
      return s && s->holes > 0;
    }, seconds);
  }

  // The stores before the subscribers that write into them: members are destroyed in reverse, and
  // the AsyncSpinner's threads may still deliver a message until a subscriber is shut down.
  Latest<InterpolatorStats> stats_;
  Latest<sensor_msgs::Image> out_;
  Latest<sensor_msgs::PointCloud2> cloud_;
  Latest<visualization_msgs::MarkerArray> poly_;
  ros::NodeHandle nh_;
  ros::Publisher image_pub_, labeled_pub_, boxes_pub_, markers_pub_;
  ros::Subscriber out_sub_, cloud_sub_, poly_sub_, stats_sub_;
  double t_ = 0.0;
};
}  // namespace

// Runs first (before any fixture subscribes): lazy while nobody listens, the configured rate (5 Hz,
// background_interpolator.test) while someone does, idle again when the listener leaves.
TEST(InterpolatorLazy, NoSubscriptionNorWorkWithoutListenersAndTheRateWithOne)
{
  ros::NodeHandle nh;
  Diagnostics diag(nh);
  ros::Publisher image_pub = nh.advertise<sensor_msgs::Image>("background_image", 5);
  ros::Publisher labeled_pub = nh.advertise<sensor_msgs::PointCloud2>("labeled", 5);
  const std::string stats_topic = nh.resolveName("interpolated/stats");
  ASSERT_TRUE(waitFor([&] { return advertised(stats_topic) && diag.get("updates") >= 0; }, 30.0))
      << "the interpolator nodelet did not come up";
  double t = 0.0;
  auto feed = [&] {
    labeled_pub.publish(labeledFrame(t += 0.1));
    image_pub.publish(backgroundImage());
  };
  // Nobody listens: 3 s of input, no subscription to the segmenter's outputs, no update.
  const size_t diag_before = diag.seen();
  ASSERT_FALSE(waitFor([&] {
    feed();
    ros::WallDuration(0.05).sleep();
    return image_pub.getNumSubscribers() > 0 || labeled_pub.getNumSubscribers() > 0;
  }, 3.0)) << "subscribed the segmenter's outputs while nobody listens";
  ASSERT_TRUE(waitFor([&] { return diag.seen() > diag_before + 1; }, 5.0));
  EXPECT_EQ(diag.get("updates"), 0) << "worked while nobody listens";

  // A listener comes: both inputs are subscribed and updates come at the configured rate.
  Latest<InterpolatorStats> stats;
  ros::Subscriber sub = nh.subscribe("interpolated/stats", 50, &Latest<InterpolatorStats>::cb, &stats);
  ASSERT_TRUE(waitFor([&] { return image_pub.getNumSubscribers() > 0 && labeled_pub.getNumSubscribers() > 0; }, 10.0))
      << "a listener did not make the interpolator subscribe its inputs";
  ASSERT_TRUE(waitFor([&] {
    feed();
    ros::WallDuration(0.05).sleep();
    return stats.n() > 0;
  }, 10.0)) << "no update with a listener";
  const size_t n0 = stats.n();
  const ros::WallTime w0 = ros::WallTime::now();
  while (ros::WallTime::now() - w0 < ros::WallDuration(4.0))
  {
    feed();
    ros::WallDuration(0.05).sleep();
  }
  const double rate = (stats.n() - n0) / (ros::WallTime::now() - w0).toSec();
  EXPECT_GT(rate, 3.0) << "configured 5 Hz";
  EXPECT_LT(rate, 6.5) << "configured 5 Hz";

  // The listener leaves: the subscriptions go and the updates stop.
  sub.shutdown();
  ASSERT_TRUE(waitFor([&] { return image_pub.getNumSubscribers() == 0 && labeled_pub.getNumSubscribers() == 0; }, 10.0))
      << "the interpolator kept its inputs after the last listener left";
  // The updater publishes at most once per diagnostic_period (1 s) from a 1 s timer, so a cycle can
  // take 2 s: wait for two arrays made after the subscriptions went (no update can start then),
  // rather than for a fixed time, before reading the final count.
  const size_t left = diag.seen();
  ASSERT_TRUE(waitFor([&] { return diag.seen() > left + 1; }, 10.0));
  const long long updates = diag.get("updates");
  EXPECT_GT(updates, 0);
  const size_t seen = diag.seen();
  ASSERT_TRUE(waitFor([&] {
    feed();
    ros::WallDuration(0.05).sleep();
    return diag.seen() > seen + 2;
  }, 10.0));
  EXPECT_EQ(diag.get("updates"), updates) << "still updating without a listener";
}

TEST_F(InterpolatorNodelet, RemovesTheRememberedObjectAndPublishesAllOutputs)
{
  // The object memory counts an object after min_hits (3) labelled frames, and the first updates
  // (5 Hz here) can come before that: feed until an update has removed it, then take the outputs
  // of the next one (the memory holds the object for object_memory, 300 s).
  ASSERT_TRUE(feedUntilRemoved()) << "no update removed the remembered object";
  ASSERT_TRUE(feedUntilOutput());
  ASSERT_TRUE(waitFor([&] { return cloud_.n() > 0 && poly_.n() > 0 && stats_.n() > 0; }, 5.0));
  const auto st = stats_.get();
  EXPECT_EQ(st->method, "border_vote");
  EXPECT_EQ(st->holes, 1u);
  EXPECT_GE(st->removed_pixels, 30u * 40u);  // the object and its margin
  EXPECT_EQ(st->filled_pixels + st->no_return_pixels, st->removed_pixels);
  const auto img = out_.get();
  ASSERT_EQ(img->encoding, "32FC1");
  ASSERT_EQ(static_cast<int>(img->width), kProj.width());
  ASSERT_EQ(static_cast<int>(img->height), kProj.height());
  const float* d = reinterpret_cast<const float*>(img->data.data());
  EXPECT_NEAR(d[160 * kProj.width() + 165], 20.f, 0.5f);  // the object is gone, the wall filled in
  EXPECT_FLOAT_EQ(d[10 * kProj.width() + 160], 20.f);    // far from the object: untouched
  EXPECT_GT(cloud_.get()->width * cloud_.get()->height, 50000u);
  const auto polys = poly_.get();
  ASSERT_GE(polys->markers.size(), 2u);  // DELETEALL, then one line strip
  EXPECT_EQ(polys->markers[1].type, visualization_msgs::Marker::LINE_STRIP);
  const auto& p = polys->markers[1].points.front();
  EXPECT_NEAR(std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z), 5.0, 0.2);  // drawn at the object's range
}

TEST_F(InterpolatorNodelet, MalformedInputIsRefusedAndTheNodeletCarriesOn)
{
  ASSERT_TRUE(feedUntilOutput());
  for (int i = 0; i < 5; ++i)
  {
    sensor_msgs::ImagePtr bad = backgroundImage();
    bad->encoding = "mono8";
    image_pub_.publish(bad);
    bad = backgroundImage();
    bad->width = 10;  // size disagrees with the data and the lattice
    image_pub_.publish(bad);
    bad = backgroundImage();
    bad->data.resize(100);  // truncated
    image_pub_.publish(bad);
    labeled_pub_.publish(labeledFrame(t_ += 0.1, false));
    labeled_pub_.publish(labeledFrame(t_ += 0.1, true, kFloat32));
    sensor_msgs::PointCloud2Ptr trunc = labeledFrame(t_ += 0.1);
    trunc->data.resize(7);
    labeled_pub_.publish(trunc);
    PixelBoxArray boxes;
    PixelBox b;
    b.x = 1e9f, b.y = 5, b.width = 10, b.height = 10;  // outside the lattice
    boxes.boxes.push_back(b);
    b.x = std::nanf(""), b.y = 5;
    boxes.boxes.push_back(b);
    boxes_pub_.publish(boxes);
    visualization_msgs::MarkerArray markers;
    visualization_msgs::Marker m;
    m.type = visualization_msgs::Marker::CUBE;
    m.header.frame_id = "livox";
    m.pose.position.x = std::numeric_limits<double>::infinity();
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = m.scale.z = 1.0;
    markers.markers.push_back(m);
    m.pose.position.x = -10.0;  // behind the sensor
    markers.markers.push_back(m);
    markers_pub_.publish(markers);
    ros::WallDuration(0.1).sleep();
  }
  // Still alive and still right. This fixture's labelled frames restarted at t = 0 (a new fixture,
  // time going back: the object memory starts again), so the object needs min_hits good frames
  // before an update removes it: feed until one has (one CI run took an update made after two).
  ASSERT_TRUE(feedUntilRemoved()) << "no update removed the remembered object after the malformed input";
  ASSERT_TRUE(feedUntilOutput());
  const float* d = reinterpret_cast<const float*>(out_.get()->data.data());
  EXPECT_NEAR(d[160 * kProj.width() + 165], 20.f, 0.5f);
}

TEST_F(InterpolatorNodelet, ExternalDetectionsAreRemovedToo)
{
  // A second object at 5 m, never foreground, reported by a detector as a pixel box.
  cv::Mat img(kProj.height(), kProj.width(), CV_32F, cv::Scalar(20.f));
  img(cv::Rect(40, 150, 20, 20)).setTo(5.f);
  std_msgs::Header h;
  h.frame_id = "livox";
  PixelBoxArray boxes;
  PixelBox b;
  b.x = 40, b.y = 150, b.width = 20, b.height = 20;
  boxes.boxes.push_back(b);
  const size_t before = out_.n();
  ASSERT_TRUE(waitFor([&] {
    labeled_pub_.publish(labeledFrame(t_ += 0.1));
    boxes_pub_.publish(boxes);
    image_pub_.publish(toImageMsg(img, h));
    ros::WallDuration(0.05).sleep();
    const auto o = out_.get();
    return out_.n() > before + 1 &&
           std::fabs(reinterpret_cast<const float*>(o->data.data())[160 * kProj.width() + 50] - 20.f) < 0.5f;
  }, 10.0));
}

TEST_F(InterpolatorNodelet, CubesInAnotherFrameAreTransformedByTf2AndMissingTransformsCounted)
{
  // A detector's frame: 2 m ahead of the sensor, turned 90 deg about z (the sensor's y is its -x).
  tf2_ros::StaticTransformBroadcaster broadcaster;
  geometry_msgs::TransformStamped tf;
  tf.header.stamp = ros::Time::now();
  tf.header.frame_id = "livox";
  tf.child_frame_id = "detector";
  tf.transform.translation.x = 2.0;
  tf.transform.rotation.z = std::sqrt(0.5);
  tf.transform.rotation.w = std::sqrt(0.5);
  broadcaster.sendTransform(tf);
  Diagnostics diag(nh_);
  // A second object at 5 m, never foreground, at pixel (50, 160): in the sensor frame P; in the
  // detector's frame R^-1 (P - t) with R^-1 (x, y) = (y, -x).
  cv::Mat img(kProj.height(), kProj.width(), CV_32F, cv::Scalar(20.f));
  img(cv::Rect(40, 150, 20, 20)).setTo(5.f);
  std_msgs::Header h;
  h.frame_id = "livox";
  const Eigen::Vector3d P = kProj.pixelDirection(50, 160) * 5.0;
  visualization_msgs::MarkerArray markers;
  visualization_msgs::Marker m;
  m.type = visualization_msgs::Marker::CUBE;
  m.action = visualization_msgs::Marker::ADD;
  m.header.frame_id = "detector";
  m.pose.position.x = P.y();
  m.pose.position.y = -(P.x() - 2.0);
  m.pose.position.z = P.z();
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 0.3;
  markers.markers.push_back(m);
  m.header.frame_id = "no_such_frame";  // no transform: skipped and counted
  markers.markers.push_back(m);
  const size_t before = out_.n();
  ASSERT_TRUE(waitFor([&] {
    labeled_pub_.publish(labeledFrame(t_ += 0.1));
    markers_pub_.publish(markers);
    image_pub_.publish(toImageMsg(img, h));
    ros::WallDuration(0.05).sleep();
    const auto o = out_.get();
    return out_.n() > before + 1 &&
           std::fabs(reinterpret_cast<const float*>(o->data.data())[160 * kProj.width() + 50] - 20.f) < 0.5f;
  }, 15.0)) << "the transformed cube was not removed";
  EXPECT_TRUE(waitFor([&] { return diag.get("detections skipped (no transform)") > 0; }, 5.0))
      << "the cube without a transform was not counted";
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "background_interpolator_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
