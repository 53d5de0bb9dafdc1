// process_bag: runs frame integration and MoG segmentation over a bag without a ROS master.
#include <sys/ioctl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <set>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <topic_tools/shape_shifter.h>

#include "livox_surveillance/pipeline_params.h"
#include "livox_surveillance/ros/background_segmenter_ros.h"
#include "livox_surveillance/ros/bag_input.h"
#include "livox_surveillance/ros/conversions.h"
#include "livox_surveillance/ros/frame_assembler.h"

using namespace livox_surveillance;

namespace
{
constexpr size_t kNamedRefusals = 20;

void usage()
{
  std::cerr << "usage: process_bag IN.bag OUT.bag [--topic TOPIC] [--params FILE.yaml] [--model FILE]\n"
               "                   [--gt-topic TOPIC|none] [--no-copy] [--quiet]\n"
               "  Integrates the lidar topic of IN.bag into frames and segments them with the MoG\n"
               "  background model, as the FrameIntegrator and BackgroundSegmenter nodelets would, and\n"
               "  writes frames, labeled, foreground, background and segmenter_stats to OUT.bag.\n"
               "  --topic   lidar topic (livox_ros_driver[2]/CustomMsg or PointCloud2; default: the CustomMsg topic,\n"
               "            else a PointCloud2 topic named .../lidar, else the first PointCloud2 topic)\n"
               "  --params  YAML of the nodelets' parameters (sensor, integration_time, absorb_time, ...)\n"
               "  --model   background model file to start from (kept unchanged) \n"
               "  --gt-topic for a CustomMsg lidar topic: the PointCloud2 companion aligned point by point\n"
               "            whose fields (the simulator's gt_label, gt_instance) are joined into the points, so\n"
               "            that evaluate can score the output (default: /livox/ground_truth beside\n"
               "            /livox/lidar when the bag has it; none: do not join)\n"
               "  --no-copy do not copy the other topics of IN.bag (ground truth companions) to OUT.bag\n";
}

void progress(size_t done, size_t total, size_t frames, bool quiet)
{
  if (quiet)
    return;
  const int width = 40;
  const double f = total ? static_cast<double>(done) / total : 1.0;
  const int filled = static_cast<int>(f * width);
  std::fprintf(stderr, "\r[%s%s] %5.1f %%  %zu frames", std::string(filled, '#').c_str(),
               std::string(width - filled, ' ').c_str(), 100.0 * f, frames);
}
}  // namespace

int main(int argc, char** argv)
{
  std::vector<std::string> pos;
  std::string topic, params_path, model_path, gt_topic = "auto";
  bool copy = true, quiet = false;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc)
      {
        std::cerr << "process_bag: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--topic") topic = value();
    else if (a == "--params") params_path = value();
    else if (a == "--model") model_path = value();
    else if (a == "--gt-topic") gt_topic = value();
    else if (a == "--no-copy") copy = false;
    else if (a == "--quiet") quiet = true;
    else if (a == "-h" || a == "--help") { usage(); return 0; }
    else if (!a.empty() && a[0] == '-') { std::cerr << "process_bag: unknown option " << a << "\n"; usage(); return 2; }
    else pos.push_back(a);
  }
  if (pos.size() != 2)
  {
    usage();
    return 2;
  }
  try
  {
    ros::Time::init();
    const PipelineParams params = params_path.empty() ? PipelineParams() : loadPipelineYaml(params_path);
    AssemblerOptions aopt;
    aopt.integrator = params.integrator;
    aopt.time_field = params.time_field;
    FrameAssembler assembler(aopt);
    BackgroundSegmenter segmenter(params.lattice, params.segmenter);
    if (!model_path.empty())
    {
      const std::string msg = segmenter.model().load(model_path);
      if (!msg.empty())
        std::cerr << "process_bag: " << msg << "\n";
    }
    LidarBagReader reader(pos[0], topic);
    std::unique_ptr<CompanionJoiner> joiner;
    if (reader.isCustom() && gt_topic != "none")
    {
      const std::string t = gt_topic == "auto" ? companionTopicFor(reader.topic()) : gt_topic;
      if (!reader.typeOf(t).empty() || gt_topic != "auto")
        joiner.reset(new CompanionJoiner(pos[0], t));  // throws naming the topic when it is unusable
    }
    rosbag::Bag out(pos[1], rosbag::bagmode::Write);
    std::cerr << "process_bag: " << reader.topic() << " (" << reader.datatype() << ", " << reader.size()
              << " messages) -> " << pos[1] << ", lattice '" << params.lattice.name << "' " << params.lattice.width
              << " x " << params.lattice.height << "\n";
    if (joiner)
      std::cerr << "process_bag: joining ground truth from " << joiner->topic() << " into the points\n";

    size_t done = 0, frames = 0, malformed = 0, skipped = 0, refused = 0;
    double seg_seconds = 0.0;
    std::set<std::string> warned;
    auto handle = [&](const std::vector<sensor_msgs::PointCloud2Ptr>& fs) {
      for (const sensor_msgs::PointCloud2Ptr& f : fs)
      {
        SegmentedFrame sf;
        std::string err;
        if (!segmentFrame(segmenter, *f, true, true, &sf, &err))
        {
          ++malformed;
          continue;
        }
        seg_seconds += sf.result.seconds;
        if (!sf.result.message.empty() && warned.insert(sf.result.message.substr(0, 40)).second)
          std::cerr << "\nprocess_bag: frame " << frames << ": " << sf.result.message << "\n";
        skipped += sf.result.status == SegmentationResult::kSkipped;
        // A bag holds no time before TIME_MIN (a sensor clock that starts at 0 stamps its first
        // frame 0): such a frame is written at TIME_MIN and keeps its own stamp.
        const ros::Time t = std::max(f->header.stamp, ros::TIME_MIN);
        out.write("frames", t, *f);
        if (sf.labeled) out.write("labeled", t, *sf.labeled);
        if (sf.foreground) out.write("foreground", t, *sf.foreground);
        if (sf.background) out.write("background", t, *sf.background);
        out.write("segmenter_stats", t, *sf.stats);
        ++frames;
      }
    };
    const auto t0 = std::chrono::steady_clock::now();
    LidarBagReader::Packet pkt;
    std::string last_error, unreadable;
    // One bad message never ends the run: it is named, counted and skipped. Only a bag that
    // cannot be read on (a corrupt chunk) stops the loop; what came before is still written.
    for (;;)
    {
      try
      {
        if (!reader.next(&pkt))
          break;
      }
      catch (const std::exception& e)
      {
        unreadable = e.what();
        break;
      }
      FrameAssembler::Result r;
      try
      {
        if (pkt.custom && joiner)
          r = assembler.add(*joiner->join(*pkt.custom));
        else if (pkt.custom)
          r = assembler.add(*pkt.custom);
        else if (pkt.cloud)
          r = assembler.add(*pkt.cloud);
        else
          r.error = pkt.error;
        handle(r.frames);
      }
      catch (const std::exception& e)
      {
        r.error = std::string("processing failed: ") + e.what();
      }
      if (!r.error.empty())
      {
        ++refused;
        // Named one by one up to a point: a bag full of glitches must not bury the summary.
        if (r.error != last_error && refused <= kNamedRefusals)
          std::cerr << "\nprocess_bag: skipped message " << done << " of " << reader.topic() << ": " << r.error << "\n";
        if (refused == kNamedRefusals)
          std::cerr << "process_bag: further skipped messages are counted, not named\n";
        last_error = r.error;
      }
      if (r.report.reset)
        std::cerr << "\nprocess_bag: time jumped back by " << r.report.jump_ns * 1e-9 << " s: integrator reset\n";
      if (r.report.adopted)
        std::cerr << "\nprocess_bag: the stream's time moved by " << r.report.moved_ns * 1e-9
                  << " s and stayed there: following it\n";
      if (++done % 50 == 0)
        progress(done, reader.size(), frames, quiet);
    }
    handle(assembler.flush());
    progress(done, reader.size(), frames, quiet);
    if (copy)
    {
      try
      {
        rosbag::Bag in(pos[0], rosbag::bagmode::Read);
        rosbag::View view(in);
        for (const rosbag::MessageInstance& m : view)
          if (m.getTopic() != reader.topic())
            out.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
      }
      catch (const std::exception& e)
      {
        std::cerr << "\nprocess_bag: copying the other topics of " << pos[0] << " stopped: " << e.what() << "\n";
        if (unreadable.empty())
          unreadable = e.what();
      }
    }
    out.close();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (joiner && joiner->missing() > 0)
      std::cerr << "\nprocess_bag: " << joiner->missing() << " of " << joiner->missing() + joiner->matched()
                << " packets had no ground truth on " << joiner->topic() << " (stamp or point count differ):"
                << " their gt_label is 255 (unknown), which evaluate leaves out";
    std::cerr << "\nprocess_bag: " << frames << " frames (" << skipped << " skipped, " << malformed
              << " malformed) in " << wall << " s; segmenter " << (frames ? 1e3 * seg_seconds / frames : 0.0)
              << " ms/frame; model coverage " << 100.0 * segmenter.model().coverage() << " %\n";
    std::cerr << "process_bag: " << done << " messages read, " << refused << " refused (" << assembler.rejectedForTime()
              << " for their times)\n";
    if (!unreadable.empty())
    {
      std::cerr << "process_bag: " << pos[0] << " cannot be read past message " << done << ": " << unreadable
                << "; everything before it was processed and written\n";
      return 1;
    }
    return 0;
  }
  catch (const std::exception& e)
  {
    std::cerr << "\nprocess_bag: " << e.what() << "\n";
    return 1;
  }
}
