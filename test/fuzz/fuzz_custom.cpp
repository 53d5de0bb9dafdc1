// Fuzz harness: serialized driver messages as a bag or a connection delivers them: a
// livox_ros_driver CustomMsg (point counts, offsets, time bases) or a PointCloud2, deserialized
// and fed to the FrameAssembler, the one path from driver messages to frames.
#include "fuzz_util.h"
#include "livox_surveillance/ros/frame_assembler.h"
#include "livox_surveillance/ros/serialized_check.h"

LIVOX_FUZZ_HARNESS(custom)
{
  using namespace livox_surveillance;
  static FrameAssembler assembler{AssemblerOptions()};  // one stream across inputs, as live
  if (size == 0)
    return 0;
  const bool cloud = data[0] & 1;
  // As the bag reader does: declared lengths checked, then deserialized, then assembled.
  return livox_surveillance_fuzz::guardedRun([&] {
    if (cloud)
    {
      sensor_msgs::PointCloud2 msg;
      if (deserializeChecked(data + 1, size - 1, &msg).empty())
        assembler.add(msg);
    }
    else
    {
      CustomMsg msg;
      if (deserializeChecked(data + 1, size - 1, &msg).empty())
        assembler.add(msg);
    }
  });
}
