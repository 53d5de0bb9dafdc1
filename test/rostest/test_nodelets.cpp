// Test-only nodelets loaded into the pipeline's manager by rostests.
#include <deque>
#include <mutex>
#include <set>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/UInt32MultiArray.h>
#include <std_msgs/UInt64.h>

namespace livox_surveillance_test
{

/// Receives `frames` in the integrator's manager and the addresses the integrator announces on
/// `frame_addresses`; publishes `zero_copy_report` = [announced, matched]: a match means the
/// very object the integrator published arrived here, with no copy and no serialisation.
class ZeroCopyProbe : public nodelet::Nodelet
{
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    report_pub_ = nh.advertise<std_msgs::UInt32MultiArray>("zero_copy_report", 10, true);
    frames_sub_ = nh.subscribe("frames", 50, &ZeroCopyProbe::frameCb, this);
    address_sub_ = nh.subscribe("frame_addresses", 50, &ZeroCopyProbe::addressCb, this);
  }

  void frameCb(const sensor_msgs::PointCloud2ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // Holding the pointers keeps their addresses from being reused by later frames.
    received_.push_back(msg);
    if (received_.size() > 100)
      received_.pop_front();
    match();
  }

  void addressCb(const std_msgs::UInt64ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_.insert(msg->data);
    ++announced_;
    match();
  }

  void match()
  {
    for (const auto& f : received_)
    {
      auto it = pending_.find(reinterpret_cast<uintptr_t>(f.get()));
      if (it != pending_.end())
      {
        pending_.erase(it);
        ++matched_;
      }
    }
    std_msgs::UInt32MultiArrayPtr r(new std_msgs::UInt32MultiArray);
    r->data = {announced_, matched_};
    report_pub_.publish(r);
  }

  std::mutex mutex_;
  std::deque<sensor_msgs::PointCloud2ConstPtr> received_;
  std::set<uintptr_t> pending_;
  uint32_t announced_ = 0, matched_ = 0;
  ros::Publisher report_pub_;
  ros::Subscriber frames_sub_, address_sub_;
};

}  // namespace livox_surveillance_test

PLUGINLIB_EXPORT_CLASS(livox_surveillance_test::ZeroCopyProbe, nodelet::Nodelet)
