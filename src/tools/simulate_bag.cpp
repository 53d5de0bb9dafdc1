// simulate_bag: writes a rosbag of a simulated scene with driver-compatible topics and ground truth.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include <unistd.h>

#include <rosbag/bag.h>
#include <tf2_msgs/TFMessage.h>
#include <topic_tools/shape_shifter.h>

#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/simulator_messages.h"

using namespace livox_surveillance;

namespace
{
const char* kUsage =
    "usage: simulate_bag [options] OUT.bag\n"
    "Simulates a Livox sensor in a scene and writes what livox_ros_driver would record, plus ground truth.\n"
    "\n"
    "  --scene NAME|FILE     shipped scene (courtyard, city_center) or a scene .yaml (default courtyard)\n"
    "  --duration S          seconds of scene time (default 60)\n"
    "  --seed N              random seed; same seed, same bag bytes (default 1)\n"
    "  --format F            custom: /livox/lidar as livox_ros_driver/CustomMsg plus /livox/ground_truth;\n"
    "                        pointcloud2: /livox/lidar as PointCloud2 with gt_label, gt_instance fields\n"
    "                        (default custom)\n"
    "  --publish-freq HZ     packets per second, as the driver's publish_freq (default 10)\n"
    "  --scan-pattern FILE   official pattern table (.npy, repeat for parts in order, or one .csv);\n"
    "                        default: the built-in Avia rosette\n"
    "  --start-time SEC      stamp of scene time 0, seconds since the epoch (default 1700000000)\n"
    "  --frame-id ID         sensor frame (default livox_frame)\n"
    "  --range-noise M       1-sigma range noise (default 0.02)\n"
    "  --package-type        record CustomMsg as livox_surveillance/CustomMsg instead of the driver's\n"
    "                        livox_ros_driver/CustomMsg (same definition and MD5 either way)\n"
    "  --quiet               no progress bar\n"
    "  -h, --help            this text\n"
    "\n"
    "Topics: /livox/lidar, /livox/ground_truth (custom format), /livox/ground_truth_objects\n"
    "(visualization_msgs/MarkerArray, true poses), /livox/background_range_image (32FC1, once),\n"
    "/tf_static (world -> frame id).\n";

[[noreturn]] void usageError(const std::string& what)
{
  std::cerr << "simulate_bag: " << what << "\n\n" << kUsage;
  std::exit(2);
}

double number(const std::string& opt, const char* text)
{
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0')
    usageError(opt + " needs a number, got '" + text + "'");
  return v;
}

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

void progress(double done, double total, bool quiet)
{
  if (quiet)
    return;
  static const bool tty = isatty(STDERR_FILENO);
  if (!tty)
  {
    // Logs get a line per tenth instead of a redrawn bar.
    static int last_tenth = -1;
    const int tenth = static_cast<int>(10 * done / total);
    if (tenth != last_tenth)
      std::fprintf(stderr, "simulate_bag: %3d%% (%.1f/%.1f s)\n", 10 * tenth, done, total);
    last_tenth = tenth;
    return;
  }
  const int width = 40;
  const int filled = static_cast<int>(width * done / total);
  std::fprintf(stderr, "\r[%s%s] %3d%% %.1f/%.1f s", std::string(filled, '#').c_str(),
               std::string(width - filled, ' ').c_str(), static_cast<int>(100 * done / total), done, total);
  if (done >= total)
    std::fprintf(stderr, "\n");
}
}  // namespace

int main(int argc, char** argv)
{
  SimulationSpec spec;
  spec.start_ns = 1700000000LL * 1000000000LL;  // fixed, so that a seed always gives the same bytes
  double duration = 60.0;
  bool quiet = false, driver_type = true;
  std::string out;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc)
        usageError(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help")
    {
      std::cout << kUsage;
      return 0;
    }
    else if (a == "--scene")
      spec.scene = value();
    else if (a == "--duration")
      duration = number(a, value());
    else if (a == "--seed")
    {
      const double s = number(a, value());
      if (s < 0 || s != std::floor(s))
        usageError("--seed needs a non-negative integer");
      spec.options.seed = static_cast<uint64_t>(s);
    }
    else if (a == "--format")
      spec.format = value();
    else if (a == "--publish-freq")
      spec.publish_freq = number(a, value());
    else if (a == "--scan-pattern")
      spec.scan_pattern.push_back(value());
    else if (a == "--start-time")
    {
      // Checked before it becomes ns: the bag's stamps must fit a ros::Time (1970 to 2106).
      const double t = number(a, value());
      if (!(t >= 0.0) || t > 4.2e9)
        usageError("--start-time must be in [0, 4.2e9] s since the epoch (what ros::Time holds)");
      spec.start_ns = static_cast<int64_t>(std::llround(t * 1e9));
    }
    else if (a == "--frame-id")
      spec.frame_id = value();
    else if (a == "--range-noise")
      spec.options.range_noise = number(a, value());
    else if (a == "--quiet")
      quiet = true;
    else if (a == "--package-type")
      driver_type = false;
    else if (!a.empty() && a[0] == '-')
      usageError("unknown option " + a);
    else if (out.empty())
      out = a;
    else
      usageError("more than one output file given");
  }
  if (out.empty())
    usageError("no output bag given");
  if (!(duration > 0.0) || duration > 86400.0)
    usageError("--duration must be in (0, 86400] s");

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
    int last_percent = -1;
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
        no_return += p.object < 0;
        foreground += p.label;
      }
      total += points.size();
      ++packets;
      const double done = schedule.endNs(k) * 1e-9;
      if (static_cast<int>(100 * done / duration) != last_percent)
      {
        last_percent = static_cast<int>(100 * done / duration);
        progress(done, duration, quiet);
      }
    }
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
