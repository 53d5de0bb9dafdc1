// Nonsense static parameters give a clear FATAL message naming them, and the nodelet stays idle.
#include <gtest/gtest.h>

#include "ros_test_utils.h"

using namespace livox_surveillance_test;

namespace
{
void expectFatal(const std::string& name, const std::string& param, XmlRpc::XmlRpcValue value, const std::string& text)
{
  ros::NodeHandle nh;
  RosoutLog log(nh);
  // The manager must be up (and publishing /rosout) before the log can hear it.
  ASSERT_TRUE(ros::service::waitForService("/manager/load_nodelet", ros::Duration(20.0)));
  ASSERT_TRUE(waitFor([&] { return log.connected(); }, 20.0));
  ros::param::set("/" + name + "/" + param, value);
  ASSERT_TRUE(loadNodelet("/manager", "/" + name, "livox_surveillance/FrameIntegrator"));
  EXPECT_TRUE(log.waitFor(text, rosgraph_msgs::Log::FATAL, 10.0)) << "expected '" << text << "'\n" << log.dump();
  // Not started: no integrator of this manager publishes frames (every one loaded here is bad).
  ros::master::V_TopicInfo topics;
  ros::master::getTopics(topics);
  for (const auto& t : topics)
    EXPECT_NE(t.name, "/frames");
}
}  // namespace

TEST(BadParameters, NegativeWindow) { expectFatal("neg_window", "integration_time", -1.0, "integration_time"); }
TEST(BadParameters, ZeroWindow) { expectFatal("zero_window", "integration_time", 0.0, "integration_time must be in [0.01, 10]"); }
TEST(BadParameters, UnknownSensor) { expectFatal("unknown_sensor", "sensor", "velodyne", "unknown sensor preset 'velodyne'"); }
TEST(BadParameters, EmptyFieldOfView) { expectFatal("empty_fov", "fov_azimuth", 0.0, "azimuth field of view"); }
TEST(BadParameters, AbsurdLattice) { expectFatal("huge_lattice", "width", 100000, "lattice width"); }
TEST(BadParameters, MaxTimeJumpBelowResetJump) { expectFatal("small_jump", "max_time_jump", 0.5, "max_time_jump must be larger"); }
TEST(BadParameters, MaxTimeJumpPastRosTime) { expectFatal("huge_jump", "max_time_jump", 1e300, "max_time_jump"); }
TEST(BadParameters, UnknownInputType) { expectFatal("bad_input", "input_type", "xml", "input_type"); }

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "bad_parameters_test");
  return RUN_ALL_TESTS();
}
