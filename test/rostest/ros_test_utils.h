// Utilities for rostest gtest nodes: waiting on conditions, collecting /rosout, loading nodelets.
#pragma once

#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <nodelet/NodeletLoad.h>
#include <nodelet/NodeletUnload.h>
#include <ros/master.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <xmlrpcpp/XmlRpcClient.h>

namespace livox_surveillance_test
{

/// @brief Spins until @p done() or @p timeout seconds of wall time have passed.
inline bool waitFor(const std::function<bool()>& done, double timeout)
{
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && ros::WallTime::now() < end)
  {
    if (done())
      return true;
    ros::spinOnce();
    ros::WallDuration(0.01).sleep();
  }
  return done();
}

/// Everything the other nodes logged (their /rosout publications) since construction.
class RosoutLog
{
public:
  explicit RosoutLog(ros::NodeHandle& nh) { sub_ = nh.subscribe("/rosout", 1000, &RosoutLog::logCb, this); }

  /// @brief Waits for a message at @p level or above that contains @p text.
  bool waitFor(const std::string& text, uint8_t level, double timeout)
  {
    return livox_surveillance_test::waitFor([&] { return contains(text, level); }, timeout);
  }
  bool contains(const std::string& text, uint8_t level)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& m : messages_)
      if (m.level >= level && m.msg.find(text) != std::string::npos)
        return true;
    return false;
  }
  std::string dump()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string all;
    for (const auto& m : messages_)
      all += "[" + std::to_string(m.level) + "] " + m.msg + "\n";
    return all;
  }
  /// @brief True once connected to every node that publishes /rosout at the master right now.
  bool connected() const
  {
    XmlRpc::XmlRpcValue args, result, payload;
    args[0] = ros::this_node::getName();
    if (!ros::master::execute("getSystemState", args, result, payload, false) || payload.size() < 1)
      return false;
    int publishers = 0;
    for (int i = 0; i < payload[0].size(); ++i)
      if (std::string(payload[0][i][0]) == "/rosout")
        publishers = payload[0][i][1].size();
    return publishers > 0 && static_cast<int>(sub_.getNumPublishers()) >= publishers;
  }

private:
  void logCb(const rosgraph_msgs::Log::ConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    messages_.push_back(*m);
  }
  ros::Subscriber sub_;
  std::mutex mutex_;
  std::vector<rosgraph_msgs::Log> messages_;
};

/// @brief Loads a nodelet into a running manager through its load_nodelet service.
inline bool loadNodelet(const std::string& manager, const std::string& name, const std::string& type)
{
  if (!ros::service::waitForService(manager + "/load_nodelet", ros::Duration(20.0)))
    return false;
  nodelet::NodeletLoad srv;
  srv.request.name = name;
  srv.request.type = type;
  return ros::service::call(manager + "/load_nodelet", srv) && srv.response.success;
}

/// @brief The process id of a running node, asked of the node itself (its XML-RPC getPid); 0
/// when the node is not registered or does not answer.
inline int pidOf(const std::string& node)
{
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node;
  if (!ros::master::execute("lookupNode", args, result, payload, false))
    return 0;
  const std::string uri = payload;  // http://host:port/
  const size_t host_at = uri.find("//") + 2, port_at = uri.rfind(':');
  if (host_at < 2 || port_at == std::string::npos || port_at < host_at)
    return 0;
  XmlRpc::XmlRpcClient client(uri.substr(host_at, port_at - host_at).c_str(), std::atoi(uri.c_str() + port_at + 1), "/");
  XmlRpc::XmlRpcValue pid_args, pid_result;
  pid_args[0] = ros::this_node::getName();
  if (!client.execute("getPid", pid_args, pid_result) || pid_result.getType() != XmlRpc::XmlRpcValue::TypeArray ||
      pid_result.size() < 3 || pid_result[2].getType() != XmlRpc::XmlRpcValue::TypeInt)
    return 0;
  return static_cast<int>(pid_result[2]);
}

}  // namespace livox_surveillance_test
