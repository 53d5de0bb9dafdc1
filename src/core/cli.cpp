// Option parsing with checked values, help and usage errors; the terminal-aware progress bar.
#include "livox_surveillance/cli.h"
#include "livox_surveillance/param_file.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <sstream>

namespace livox_surveillance
{
namespace
{
template <typename T>
std::string rangeText(T min, T max)
{
  std::ostringstream s;
  s << "[" << min << ", " << max << "]";
  return s.str();
}
}  // namespace

CommandLine::CommandLine(std::string tool, std::string synopsis, std::string description)
  : tool_(std::move(tool)), synopsis_(std::move(synopsis)), description_(std::move(description))
{
}

void CommandLine::flag(const std::string& name, bool* value, const std::string& help)
{
  options_.push_back({name, "", help, false, [value](const std::string&) {
                        *value = true;
                        return std::string();
                      }});
}

void CommandLine::option(const std::string& name, std::string* value, const std::string& meta,
                         const std::string& help)
{
  options_.push_back({name, meta, help, true, [value](const std::string& v) {
                        *value = v;
                        return std::string();
                      }});
}

std::string CommandLine::number(const std::string& text, double min, double max, double* out, Interval interval)
{
  double d = 0.0;
  if (!parseFinite(text, &d))
    return "expected a number, got '" + text + "'";
  const bool open_min = interval != kClosed, open_max = interval == kOpen;
  if (d < min || d > max || (open_min && d == min) || (open_max && d == max))
  {
    std::ostringstream range;
    if (max == kUnbounded)
      range << "must be " << (open_min ? "> " : ">= ") << min;
    else
      range << "must be in " << (open_min ? "(" : "[") << min << ", " << max << (open_max ? ")" : "]");
    return range.str() + ", got " + text;
  }
  *out = d;
  return std::string();
}

void CommandLine::option(const std::string& name, double* value, const std::string& meta, const std::string& help,
                         double min, double max, Interval interval)
{
  options_.push_back({name, meta, help, true,
                      [=](const std::string& v) { return number(v, min, max, value, interval); }});
}

void CommandLine::option(const std::string& name, int* value, const std::string& meta, const std::string& help,
                         int min, int max)
{
  options_.push_back({name, meta, help, true, [=](const std::string& v) {
                        char* end = nullptr;
                        errno = 0;
                        const long l = std::strtol(v.c_str(), &end, 10);
                        if (v.empty() || *end != '\0' || errno == ERANGE)
                          return "expected a whole number, got '" + v + "'";
                        if (l < min || l > max)
                          return "must be in " + rangeText(min, max) + ", got " + v;
                        *value = static_cast<int>(l);
                        return std::string();
                      }});
}

void CommandLine::repeated(const std::string& name, std::vector<std::string>* values, const std::string& meta,
                           const std::string& help)
{
  options_.push_back({name, meta, help, true, [values](const std::string& v) {
                        values->push_back(v);
                        return std::string();
                      }});
}

void CommandLine::positional(std::vector<std::string>* values, const std::string& meta, size_t min, size_t max)
{
  positional_ = values;
  positional_meta_ = meta;
  positional_min_ = min;
  positional_max_ = max;
}

const CommandLine::Option* CommandLine::find(const std::string& name) const
{
  for (const Option& o : options_)
    if (o.name == name)
      return &o;
  return nullptr;
}

CommandLine::Outcome CommandLine::tryParse(int argc, const char* const* argv)
{
  message_.clear();
  std::vector<std::string> loose;
  bool only_positional = false;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    const bool looks_like_option =
        a.size() >= 2 && a[0] == '-' && !std::isdigit(static_cast<unsigned char>(a[1])) && a[1] != '.';
    if (only_positional || !looks_like_option)
    {
      loose.push_back(a);  // "-" alone and negative numbers are arguments
      continue;
    }
    if (a == "--")
    {
      only_positional = true;
      continue;
    }
    if (a == "-h" || a == "--help")
      return kHelp;
    const size_t eq = a.find('=');
    const std::string name = a.substr(0, eq);
    if (a[1] != '-')
    {
      message_ = "unknown option " + name + " (options are written --name)";
      return kUsage;
    }
    const Option* o = find(name);
    if (!o)
    {
      message_ = "unknown option " + name;
      return kUsage;
    }
    std::string value;
    if (!o->takes_value)
    {
      if (eq != std::string::npos)
      {
        message_ = name + " takes no value";
        return kUsage;
      }
    }
    else if (eq != std::string::npos)
      value = a.substr(eq + 1);
    else if (i + 1 < argc)
      value = argv[++i];
    else
    {
      message_ = name + " needs a value (" + o->meta + ")";
      return kUsage;
    }
    const std::string err = o->set(value);
    if (!err.empty())
    {
      message_ = name + ": " + err;
      return kUsage;
    }
  }
  if (!positional_ && !loose.empty())
  {
    message_ = "unexpected argument '" + loose.front() + "'";
    return kUsage;
  }
  if (positional_)
  {
    if (loose.size() < positional_min_)
    {
      message_ = "missing " + positional_meta_;
      return kUsage;
    }
    if (loose.size() > positional_max_)
    {
      message_ = "unexpected argument '" + loose[positional_max_] + "'";
      return kUsage;
    }
    *positional_ = loose;
  }
  return kRun;
}

void CommandLine::fail(const std::string& message) const
{
  std::cerr << tool_ << ": " << message << "\n(see " << tool_ << " --help)\n";
  std::exit(2);
}

void CommandLine::parse(int argc, char** argv)
{
  switch (tryParse(argc, argv))
  {
    case kRun:
      return;
    case kHelp:
      std::cout << help();
      std::exit(0);
    case kUsage:
      fail(message_);
  }
}

std::string CommandLine::help() const
{
  std::ostringstream s;
  s << "usage: " << tool_ << " " << synopsis_ << "\n";
  if (!description_.empty())
    s << description_ << (description_.back() == '\n' ? "" : "\n");
  if (!options_.empty())
    s << "options:\n";
  size_t w = 10;
  for (const Option& o : options_)
    w = std::max(w, o.name.size() + (o.meta.empty() ? 0 : o.meta.size() + 1));
  for (const Option& o : options_)
  {
    std::string left = o.name + (o.meta.empty() ? "" : " " + o.meta);
    s << "  " << left << std::string(w + 2 - left.size(), ' ') << o.help << "\n";
  }
  s << "  -h, --help" << std::string(w > 8 ? w - 8 : 2, ' ') << "this help\n";
  return s.str();
}

bool ProgressBar::terminal()
{
  const char* ci = std::getenv("CI");
  return ::isatty(STDERR_FILENO) == 1 && !(ci && *ci);
}

ProgressBar::ProgressBar(std::string label, bool enabled) : label_(std::move(label)), enabled_(enabled) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(double fraction, const std::string& text)
{
  if (!enabled_)
    return;
  const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  fraction = std::min(1.0, std::max(0.0, fraction));
  if (drawn_ && now - last_draw_ < 0.1 && fraction < 1.0)
    return;
  last_draw_ = now;
  constexpr int kWidth = 40;
  const int filled = static_cast<int>(fraction * kWidth);
  std::fprintf(stderr, "\r%s%s[%s%s] %5.1f %%  %s\033[K", label_.c_str(), label_.empty() ? "" : " ",
               std::string(filled, '#').c_str(), std::string(kWidth - filled, ' ').c_str(), 100.0 * fraction,
               text.c_str());
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::finish()
{
  if (enabled_ && drawn_)
  {
    std::fputc('\n', stderr);
    std::fflush(stderr);
  }
  drawn_ = false;
}

}  // namespace livox_surveillance
