// Keeps exceptions inside the callback that raised them: a nodelet manager is one process.
#pragma once

#include <atomic>
#include <exception>
#include <mutex>
#include <string>

#include <ros/console.h>

namespace livox_surveillance
{

/// Runs callbacks (subscriptions, timers, services, reconfiguration, diagnostics) so that no
/// exception leaves them: an exception escaping one callback would end every nodelet of the
/// manager. What was caught is logged (throttled, with the nodelet's name and the callback's),
/// counted and kept for diagnostics; the next message is served as usual.
class CallbackGuard
{
public:
  explicit CallbackGuard(std::string name) : name_(std::move(name)) {}

  /// @brief Runs @p f; true when it returned normally, false when it threw (logged and counted).
  template <class F>
  bool run(const char* where, F&& f) noexcept
  {
    try
    {
      f();
      return true;
    }
    catch (const std::exception& e)
    {
      record(where, e.what());
    }
    catch (...)
    {
      record(where, "an exception that is not a std::exception");
    }
    return false;
  }

  /// @brief Exceptions caught since construction.
  uint64_t count() const { return count_.load(); }
  /// @brief The last one, as "callback: what", or "" if none.
  std::string last() const
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_;
  }

private:
  void record(const char* where, const char* what) noexcept
  {
    ++count_;
    try
    {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        last_ = std::string(where) + ": " + what;
      }
      ROS_ERROR_STREAM_THROTTLE_NAMED(1.0, name_, name_ << ": " << where << " failed and was skipped: " << what);
    }
    catch (...)  // out of memory while reporting: the count above still says it happened
    {
    }
  }

  const std::string name_;
  std::atomic<uint64_t> count_{0};
  mutable std::mutex mutex_;
  std::string last_;
};

}  // namespace livox_surveillance
