// simulate_bag: writes a rosbag of a simulated scene with driver-compatible topics and ground truth.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>


#include <rosbag/bag.h>
#include <tf2_msgs/TFMessage.h>
#include <topic_tools/shape_shifter.h>

#include "livox_surveillance/cli.h"
#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/simulator_messages.h"

using namespace livox_surveillance;

namespace
{
// Writes a CustomMsg under the driver's own type name, livox_ros_driver/CustomMsg: same text,
// same MD5, so a bag from here and one recorded from the real driver cannot be told apart.
void writeAsDriverType(rosbag::Bag* bag, const std::string& topic, const ros::Time& t, const CustomMsg& msg)
{
  std::vector<uint8_t> buffer(ros::serialization::serializationLength(msg));
  ros::serialization::OStream out(buffer.data(), static_cast<uint32_t>(buffer.size()));
  ros::serialization::serialize(out, msg);
  topic_tools::ShapeShifter shifter;
  shifter.morph(ros::message_traits::md5sum(msg), "livox_ros_driver/CustomMsg", ros::message_traits::definition(msg),
                "");
  ros::serialization::IStream in(buffer.data(), static_cast<uint32_t>(buffer.size()));
  shifter.read(in);
  bag->write(topic, t, shifter);
}

}  // namespace

int main(int argc, char** argv)
{
  SimulationSpec spec;
  double duration = 60.0, seed = 1.0, start_time = 1700000000.0;  // fixed: a seed always gives the same bytes
  bool quiet = false, package_type = false;
  std::vector<std::string> out_arg;
  CommandLine cli("simulate_bag", "[options] OUT.bag",
                  "Simulates a Livox sensor in a scene and writes what livox_ros_driver would record, plus ground\n"
                  "truth. Topics: /livox/lidar, /livox/ground_truth (custom format), /livox/ground_truth_objects\n"
                  "(visualization_msgs/MarkerArray, true poses), /livox/background_range_image (32FC1, once),\n"
                  "/tf_static (world -> frame id).");
  cli.option("--scene", &spec.scene, "NAME|FILE",
             "shipped scene (courtyard, city_center, street) or a scene .yaml (default courtyard)");
  cli.option("--duration", &duration, "S", "seconds of scene time (default 60)", 1e-3, 86400.0);
  cli.option("--seed", &seed, "N", "random seed; same seed, same bag bytes (default 1)", 0.0, 4294967295.0);
  cli.option("--format", &spec.format, "F",
             "custom: /livox/lidar as livox_ros_driver/CustomMsg plus /livox/ground_truth; pointcloud2: "
             "/livox/lidar as PointCloud2 with gt_label, gt_instance fields (default custom)");
  cli.option("--publish-freq", &spec.publish_freq, "HZ", "packets per second, as the driver's publish_freq (default 10)",
             0.1, 10000.0);
  cli.repeated("--scan-pattern", &spec.scan_pattern, "FILE",
               "official pattern table (.npy, repeat for parts in order, or one .csv); default: the built-in Avia rosette");
  // Checked before it becomes ns: the bag's stamps must fit a ros::Time (1970 to 2106).
  cli.option("--start-time", &start_time, "SEC", "stamp of scene time 0, seconds since the epoch (default 1700000000)",
             0.0, 4.2e9);
  cli.option("--frame-id", &spec.frame_id, "ID", "sensor frame (default livox_frame)");
  cli.option("--range-noise", &spec.options.range_noise, "M", "1-sigma range noise (default 0.02)", 0.0, 10.0);
  // Weather (README "Weather"): given flags replace the scene file's `weather:` values.
  for (const WeatherFlags::Number& f : WeatherFlags::numbers())
    cli.option(f.option, &(spec.weather.*f.field), f.meta, f.help, f.lo, f.hi);
  cli.flag("--dual-return", &spec.weather.dual_return,
           "Avia dual-return mode: two returns per shot (tag bits 4-5), the shot rate halved");
  cli.flag("--package-type", &package_type,
           "record CustomMsg as livox_surveillance/CustomMsg instead of the driver's livox_ros_driver/CustomMsg "
           "(same definition and MD5 either way)");
  cli.flag("--quiet", &quiet, "no progress bar (it is drawn only on a terminal anyway)");
  cli.positional(&out_arg, "OUT.bag", 1, 1);
  cli.parse(argc, argv);
  if (seed != std::floor(seed))
  {
    std::cerr << "simulate_bag: --seed needs a whole number, got " << seed << "\n(see simulate_bag --help)\n";
    return 2;
  }
  spec.options.seed = static_cast<uint64_t>(seed);
  spec.start_ns = static_cast<int64_t>(std::llround(start_time * 1e9));
  const bool driver_type = !package_type;
  const std::string& out = out_arg[0];

  std::unique_ptr<Simulator> sim;
  try
  {
    sim = makeSimulator(spec);
  }
  catch (const std::exception& e)
  {
    std::cerr << "simulate_bag: " << e.what() << "\n";
    return 1;
  }

  const auto wall0 = std::chrono::steady_clock::now();
  rosbag::Bag bag;
  try
  {
    bag.open(out, rosbag::bagmode::Write);
  }
  catch (const std::exception& e)
  {
    std::cerr << "simulate_bag: cannot write " << out << ": " << e.what() << "\n";
    return 1;
  }
  uint64_t total = 0, no_return = 0, foreground = 0, packets = 0;
  try
  {
    const ros::Time t0 = fromNs(spec.start_ns);
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(sensorTransform(*sim, spec.start_ns, spec.world_frame, spec.frame_id));
    bag.write("/tf_static", t0, tf);
    std_msgs::Header image_header;
    image_header.stamp = t0;
    image_header.frame_id = spec.frame_id;
    bag.write("/livox/background_range_image", t0,
              toImageMsg(sim->backgroundImage(latticePreset(sim->scene().sensor)), image_header));

    const PacketSchedule schedule(*sim, spec.publish_freq, spec.start_ns);
    const int64_t end_ns = static_cast<int64_t>(std::llround(duration * 1e9));
    std::vector<SimPoint> points;
    ProgressBar bar("simulate_bag", !quiet && ProgressBar::terminal());
    for (uint64_t k = 0; schedule.endNs(k) <= end_ns; ++k)
    {
      const uint64_t first = schedule.firstPoint(k);
      sim->simulate(first, schedule.pointCount(k), &points);
      const ros::Time stamp = fromNs(schedule.stampNs(first));
      if (spec.format == "custom")
      {
        CustomMsgPtr msg = toCustomMsg(points, *sim, first, spec.start_ns, spec.frame_id);
        if (driver_type)
          writeAsDriverType(&bag, "/livox/lidar", stamp, *msg);
        else
          bag.write("/livox/lidar", stamp, msg);
        bag.write("/livox/ground_truth", stamp, toGroundTruthMsg(points, msg->header));
      }
      else
        bag.write("/livox/lidar", stamp, toLidarCloudMsg(points, *sim, first, spec.start_ns, spec.frame_id));
      bag.write("/livox/ground_truth_objects", stamp,
                toObjectMarkers(*sim, sim->pointTimeNs(first) * 1e-9, schedule.stampNs(first), spec.world_frame));
      for (const SimPoint& p : points)
      {
        no_return += p.object == -1;
        foreground += p.label;
      }
      total += points.size();
      ++packets;
      const double done = schedule.endNs(k) * 1e-9;
      char text[64];
      std::snprintf(text, sizeof text, "%.1f/%.1f s", done, duration);
      bar.update(done / duration, text);
    }
    bar.finish();
    bag.close();
  }
  catch (const std::exception& e)  // a full disk, a failing simulation: name it, never abort
  {
    std::cerr << "\nsimulate_bag: writing " << out << " failed: " << e.what() << "\n";
    return 1;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  std::printf("simulate_bag: wrote %s: scene %s, %.1f s, %lu packets, %lu points (%lu no-return, %lu foreground), "
              "%.1f s wall time, %.1fx real time\n",
              out.c_str(), sim->scene().name.c_str(), duration, static_cast<unsigned long>(packets),
              static_cast<unsigned long>(total), static_cast<unsigned long>(no_return),
              static_cast<unsigned long>(foreground), wall, duration / wall);
  return 0;
}
