// loader_watchdog: with a respawning nodelet manager (pipeline.launch respawn:=true), restarts the
// nodelet loaders that a killed manager left behind.
//
// Why it is needed: a `nodelet load` process exits (and roslaunch respawns it, reloading its
// nodelet into the new manager) when its bond to the manager breaks. bondcpp (1.8.6, Debian's and
// upstream's) starts a bond's heartbeat timer only at the sister's SECOND status message: the
// WaitingForSister -> Alive transition cancels the connect timer and starts nothing (BondSM.sm,
// BondSM::Connected()). A loader that received exactly one status from the manager, the first
// second or two after its nodelet was loaded, therefore never sees the bond break when the
// manager dies: it stays up forever and its nodelet is never loaded again (what
// pipeline_respawn.test hit when it killed the manager right after the pipeline started).
//
// What it does (by hand: nodelet_core has no supervisor of its loaders): every half second it asks
// the manager for its nodelets (~list) and the master for the manager's and those loaders' XML-RPC
// URIs. When the manager's URI changes (a new process), every loader of the old manager whose URI
// is still the same `~grace` seconds later (the same process: its bond did not break, or it would
// have exited and come back with a new URI) is told to shut down over XML-RPC, as `rosnode kill`
// does; roslaunch then respawns it and it loads its nodelet into the new manager.
//   rosrun livox_surveillance loader_watchdog MANAGER [--grace S]     (MANAGER relative to the node's namespace)
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nodelet/NodeletList.h>
#include <ros/master.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcClient.h>

#include "livox_surveillance/cli.h"
#include "livox_surveillance/ros/callback_guard.h"

namespace
{
// The XML-RPC URI of @p node from the master, "" when it is not registered.
std::string uriOf(const std::string& node)
{
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node;
  if (!ros::master::execute("lookupNode", args, result, payload, false) ||
      payload.getType() != XmlRpc::XmlRpcValue::TypeString)
    return "";
  return static_cast<std::string>(payload);
}

// Asks the node at @p uri to shut down (the slave API's shutdown, as rosnode kill).
bool shutdownNode(const std::string& uri, const std::string& why)
{
  std::string host;
  uint32_t port = 0;
  if (!ros::network::splitURI(uri, host, port))
    return false;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue args, result;
  args[0] = ros::this_node::getName();
  args[1] = why;
  return client.execute("shutdown", args, result);
}

class LoaderWatchdog
{
public:
  LoaderWatchdog(ros::NodeHandle& nh, const std::string& manager, double grace)
    : guard_(ros::this_node::getName()), manager_(ros::names::resolve(manager)), grace_(grace)
  {
    list_ = nh.serviceClient<nodelet::NodeletList>(manager_ + "/list");
    timer_ = nh.createSteadyTimer(ros::WallDuration(0.5), [this](const ros::SteadyTimerEvent&) {
      guard_.run("watch timer", [this] { watch(); });
    });
    ROS_INFO_STREAM(ros::this_node::getName() << ": watching the loaders of " << manager_ << " (grace " << grace_
                                              << " s)");
  }

private:
  void watch()
  {
    const std::string uri = uriOf(manager_);
    if (uri.empty())
      return;
    if (uri != manager_uri_)
    {
      if (!manager_uri_.empty())
      {
        // A new manager process: the old one's loaders should exit by themselves within the
        // bond's heartbeat timeout. Remember which process each one was.
        suspects_.clear();
        for (const std::string& name : loaded_)
        {
          const std::string u = uriOf(name);
          if (!u.empty())
            suspects_[name] = u;
        }
        deadline_ = ros::SteadyTime::now() + ros::WallDuration(grace_);
        ROS_WARN_STREAM(ros::this_node::getName() << ": " << manager_ << " was restarted; " << suspects_.size()
                                                  << " loader(s) of the old one must follow within " << grace_ << " s");
      }
      manager_uri_ = uri;
      loaded_.clear();
    }
    nodelet::NodeletList srv;
    if (list_.exists() && list_.call(srv))
      for (const std::string& n : srv.response.nodelets)
        loaded_.insert(n);
    if (!suspects_.empty() && ros::SteadyTime::now() > deadline_)
    {
      for (const auto& s : suspects_)
        if (uriOf(s.first) == s.second)  // the same process: its bond did not break
        {
          const bool told = shutdownNode(s.second, "its bond to a restarted nodelet manager did not break");
          ROS_WARN_STREAM(ros::this_node::getName()
                          << ": loader " << s.first << " kept its bond to the dead manager for " << grace_
                          << " s; " << (told ? "told it to shut down (respawned by roslaunch)"
                                             : "could not reach it to shut it down"));
        }
      suspects_.clear();
    }
  }

  livox_surveillance::CallbackGuard guard_;
  std::string manager_, manager_uri_;
  double grace_ = 8.0;
  ros::ServiceClient list_;
  ros::SteadyTimer timer_;
  std::set<std::string> loaded_;                  // nodelets of the current manager, as it listed them
  std::map<std::string, std::string> suspects_;   // loader -> its URI when the manager was restarted
  ros::SteadyTime deadline_;
};
}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "loader_watchdog");  // takes the remappings (__name:=, __ns:=) out of argv
  std::vector<std::string> manager;
  double grace = 8.0;
  livox_surveillance::CommandLine cli(
      "loader_watchdog", "MANAGER [--grace S]",
      "Restarts (over XML-RPC shutdown; roslaunch respawns them) the nodelet loaders of MANAGER that\n"
      "outlive a restart of MANAGER by S seconds: a loader whose bond saw one heartbeat only never\n"
      "notices its manager's death. Run by pipeline.launch / sensor_host.launch respawn:=true.");
  cli.option("--grace", &grace, "S", "seconds a loader has to exit by itself (bond heartbeat timeout 4 s; default 8)",
             1.0, 600.0);
  cli.positional(&manager, "MANAGER", 1, 1);
  cli.parse(argc, argv);
  ros::NodeHandle nh;
  LoaderWatchdog watchdog(nh, manager[0], grace);
  ros::spin();
  return 0;
}
