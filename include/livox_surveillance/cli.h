// The command-line layer of the tools: options with checked values, --help, usage errors
// (exit 2), and one terminal-aware progress bar.
#pragma once

#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace livox_surveillance
{

/// Declares a tool's options, parses argv and prints the help. Every tool parses the same way:
/// `--name VALUE` or `--name=VALUE`, numbers checked whole (`--warmup abc` and `--runs 2.5` are
/// refused, naming the option) and against their range, unknown options and missing values
/// refused; a usage error prints "TOOL: message" and "(see TOOL --help)" on stderr and exits 2,
/// --help (-h) prints the help on stdout and exits 0.
class CommandLine
{
public:
  /// @param synopsis the arguments after the tool's name, e.g. "IN.bag [options]".
  /// @param description what the tool does, printed by --help above the options.
  CommandLine(std::string tool, std::string synopsis, std::string description);

  /// Which ends of a number's range are allowed: kClosed [min, max], kOpenMin (min, max],
  /// kOpen (min, max). A max of kUnbounded reads "> min" in messages: a positive number is
  /// (0.0, kUnbounded, kOpenMin).
  enum Interval
  {
    kClosed,
    kOpenMin,
    kOpen,
  };
  static constexpr double kUnbounded = std::numeric_limits<double>::max();

  void flag(const std::string& name, bool* value, const std::string& help);
  void option(const std::string& name, std::string* value, const std::string& meta, const std::string& help);
  /// @brief A number in [min, max] (both inclusive unless @p interval says otherwise).
  void option(const std::string& name, double* value, const std::string& meta, const std::string& help,
              double min, double max, Interval interval = kClosed);
  void option(const std::string& name, int* value, const std::string& meta, const std::string& help, int min,
              int max);
  /// @brief An option that may be given several times; each value is appended.
  void repeated(const std::string& name, std::vector<std::string>* values, const std::string& meta,
                const std::string& help);
  /// @brief The arguments that are not options, between @p min and @p max of them.
  void positional(std::vector<std::string>* values, const std::string& meta, size_t min, size_t max);

  enum Outcome
  {
    kRun,    ///< parsed: run the tool
    kHelp,   ///< --help was given: exit 0
    kUsage,  ///< usage error (message()): exit 2
  };
  /// @brief Parses without printing or exiting (for tests; parse() is what the tools call).
  Outcome tryParse(int argc, const char* const* argv);
  /// @brief Parses; prints the help and exits 0 on --help, prints the error and exits 2 on a usage error.
  void parse(int argc, char** argv);

  /// @brief Prints "TOOL: message" and "(see TOOL --help)" on stderr and exits 2: for the checks
  /// after parse() (a method name, a list of numbers).
  [[noreturn]] void fail(const std::string& message) const;

  /// @brief The check of a number option, for values the tool splits itself (a comma list):
  /// "" and *out set, or the error ("expected a number, got 'x'", "must be in [0, 10], got 11").
  static std::string number(const std::string& text, double min, double max, double* out,
                            Interval interval = kClosed);

  const std::string& message() const { return message_; }
  std::string help() const;
  const std::string& tool() const { return tool_; }

private:
  struct Option
  {
    std::string name, meta, help;
    bool takes_value = true;
    std::function<std::string(const std::string&)> set;  // "" or the error
  };
  const Option* find(const std::string& name) const;

  std::string tool_, synopsis_, description_;
  std::vector<Option> options_;
  std::vector<std::string>* positional_ = nullptr;
  std::string positional_meta_;
  size_t positional_min_ = 0, positional_max_ = 0;
  std::string message_;
};

/// A progress bar on stderr, drawn only when stderr is a terminal and $CI is not set: logs,
/// pipes and CI runs get no carriage-return noise. finish() (or the destructor) ends the line.
class ProgressBar
{
public:
  explicit ProgressBar(std::string label = "", bool enabled = ProgressBar::terminal());
  ~ProgressBar();

  /// @brief Redraws at @p fraction (0-1) with a short text, at most ~10 times a second.
  void update(double fraction, const std::string& text = "");
  void finish();
  bool enabled() const { return enabled_; }

  /// @brief True when stderr is a terminal and the CI environment variable is unset or empty.
  static bool terminal();

private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  double last_draw_ = -1.0;
};

}  // namespace livox_surveillance
