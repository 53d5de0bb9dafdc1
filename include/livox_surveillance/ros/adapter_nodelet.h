// The one nodelet shape of the package: construct a job's ROS adapter, report bad parameters.
#pragma once

#include <memory>

#include <nodelet/nodelet.h>

namespace livox_surveillance
{

/// A nodelet that owns one ROS adapter class, constructed as Adapter(nh, private_nh, name) in
/// onInit(). The adapter throws on bad static parameters; the nodelet then logs a FATAL
/// message naming them and stays idle, so the rest of the manager keeps running.
template <class Adapter>
class AdapterNodelet : public nodelet::Nodelet
{
protected:
  void onInit() override
  {
    try
    {
      impl_.reset(new Adapter(getNodeHandle(), getPrivateNodeHandle(), getName()));
    }
    catch (const std::exception& e)
    {
      NODELET_FATAL("%s: not started: %s", getName().c_str(), e.what());
    }
  }

private:
  std::unique_ptr<Adapter> impl_;
};

}  // namespace livox_surveillance
