// Tests of the tools' command-line layer: checked numbers, help, unknown options, positionals.
#include <stdlib.h>

#include <gtest/gtest.h>

#include "livox_surveillance/cli.h"

using namespace livox_surveillance;

namespace
{
struct Tool
{
  double warmup = 10.0;
  int runs = 5;
  std::string params;
  bool quiet = false;
  std::vector<std::string> bags, parts;
  CommandLine cli{"evaluate", "OUT.bag [OUT2.bag ...] [options]", "Scores labelled bags."};

  Tool()
  {
    cli.option("--warmup", &warmup, "S", "warm-up in seconds", 0.0, 1e6);
    cli.option("--runs", &runs, "N", "runs", 1, 100);
    cli.option("--params", &params, "FILE", "parameter file");
    cli.flag("--quiet", &quiet, "no progress");
    cli.repeated("--scan-pattern", &parts, "FILE", "a part of the table (repeat)");
    cli.positional(&bags, "OUT.bag", 1, 10);
  }
  CommandLine::Outcome parse(std::vector<const char*> args)
  {
    args.insert(args.begin(), "evaluate");
    return cli.tryParse(static_cast<int>(args.size()), args.data());
  }
};
}  // namespace

TEST(CommandLine, ParsesValuesInBothFormsAndPositionals)
{
  Tool t;
  ASSERT_EQ(t.parse({"a.bag", "--warmup", "2.5", "--runs=3", "--params", "p.yaml", "b.bag", "--quiet",
                     "--scan-pattern", "x.npy", "--scan-pattern=y.npy"}),
            CommandLine::kRun)
      << t.cli.message();
  EXPECT_DOUBLE_EQ(t.warmup, 2.5);
  EXPECT_EQ(t.runs, 3);
  EXPECT_EQ(t.params, "p.yaml");
  EXPECT_TRUE(t.quiet);
  EXPECT_EQ(t.bags, (std::vector<std::string>{"a.bag", "b.bag"}));
  EXPECT_EQ(t.parts, (std::vector<std::string>{"x.npy", "y.npy"}));
}

TEST(CommandLine, BadNumbersAreUsageErrorsNamingTheOption)
{
  {
    Tool t;  // once an uncaught std::invalid_argument from std::stod (exit 134)
    EXPECT_EQ(t.parse({"a.bag", "--warmup", "abc"}), CommandLine::kUsage);
    EXPECT_EQ(t.cli.message(), "--warmup: expected a number, got 'abc'");
  }
  {
    Tool t;
    EXPECT_EQ(t.parse({"a.bag", "--warmup", "3s"}), CommandLine::kUsage);
    EXPECT_NE(t.cli.message().find("--warmup"), std::string::npos);
  }
  {
    Tool t;
    EXPECT_EQ(t.parse({"a.bag", "--runs", "2.5"}), CommandLine::kUsage);
    EXPECT_EQ(t.cli.message(), "--runs: expected a whole number, got '2.5'");
  }
  {
    Tool t;
    EXPECT_EQ(t.parse({"a.bag", "--runs", "0"}), CommandLine::kUsage);
    EXPECT_EQ(t.cli.message(), "--runs: must be in [1, 100], got 0");
  }
  {
    Tool t;
    EXPECT_EQ(t.parse({"a.bag", "--warmup", "nan"}), CommandLine::kUsage);
    EXPECT_EQ(t.parse({"a.bag", "--runs", "99999999999999999999"}), CommandLine::kUsage);
  }
}

// Open ends for the tools' "positive number" and "(0, 0.5)" options; number() for values a tool
// splits itself (benchmark_registration --pyramid 0.4,0.1,0).
TEST(CommandLine, OpenRangesAndNumbersOfAList)
{
  double positive = 1.0, share = 0.05;
  CommandLine cli("tool", "[options]", "");
  cli.option("--max-range", &positive, "M", "range", 0.0, CommandLine::kUnbounded,
             CommandLine::kOpenMin);
  cli.option("--share", &share, "F", "share", 0.0, 0.5, CommandLine::kOpen);
  const auto parse = [&](std::vector<const char*> args) {
    args.insert(args.begin(), "tool");
    return cli.tryParse(static_cast<int>(args.size()), args.data());
  };
  EXPECT_EQ(parse({"--max-range", "0"}), CommandLine::kUsage);
  EXPECT_EQ(cli.message(), "--max-range: must be > 0, got 0");
  EXPECT_EQ(parse({"--max-range", "1e-9", "--share", "0.49"}), CommandLine::kRun);
  EXPECT_DOUBLE_EQ(positive, 1e-9);
  EXPECT_DOUBLE_EQ(share, 0.49);
  EXPECT_EQ(parse({"--share", "0.5"}), CommandLine::kUsage);
  EXPECT_EQ(cli.message(), "--share: must be in (0, 0.5), got 0.5");
  EXPECT_EQ(parse({"--share", "0"}), CommandLine::kUsage);

  double v = -1.0;
  EXPECT_EQ(CommandLine::number("0.25", 0, 10, &v), "");
  EXPECT_DOUBLE_EQ(v, 0.25);
  EXPECT_EQ(CommandLine::number("11", 0, 10, &v), "must be in [0, 10], got 11");
  EXPECT_EQ(CommandLine::number("", 0, 10, &v), "expected a number, got ''");
  EXPECT_DOUBLE_EQ(v, 0.25);
}

TEST(CommandLine, UnknownOptionsMissingValuesAndArgumentCounts)
{
  Tool t;
  EXPECT_EQ(t.parse({"a.bag", "--warmpu", "3"}), CommandLine::kUsage);
  EXPECT_EQ(t.cli.message(), "unknown option --warmpu");
  EXPECT_EQ(t.parse({"a.bag", "-x"}), CommandLine::kUsage);
  EXPECT_EQ(t.parse({"a.bag", "--warmup"}), CommandLine::kUsage);
  EXPECT_EQ(t.cli.message(), "--warmup needs a value (S)");
  EXPECT_EQ(t.parse({"a.bag", "--quiet=yes"}), CommandLine::kUsage);
  EXPECT_EQ(t.parse({}), CommandLine::kUsage);
  EXPECT_EQ(t.cli.message(), "missing OUT.bag");
  EXPECT_EQ(t.parse({"--", "--odd-name.bag"}), CommandLine::kRun);
  EXPECT_EQ(t.bags, (std::vector<std::string>{"--odd-name.bag"}));
}

TEST(CommandLine, HelpListsEveryOption)
{
  Tool t;
  EXPECT_EQ(t.parse({"--help"}), CommandLine::kHelp);
  EXPECT_EQ(t.parse({"a.bag", "-h"}), CommandLine::kHelp);
  const std::string h = t.cli.help();
  EXPECT_EQ(h.find("usage: evaluate OUT.bag"), 0u);
  for (const char* o : {"--warmup S", "--runs N", "--params FILE", "--quiet", "--scan-pattern FILE", "--help"})
    EXPECT_NE(h.find(o), std::string::npos) << o << "\n" << h;
}

TEST(ProgressBar, QuietWhenNotATerminal)
{
  // CI set (or stderr not a terminal, as under catkin): nothing may be drawn.
  ::setenv("CI", "1", 1);
  EXPECT_FALSE(ProgressBar::terminal());
  testing::internal::CaptureStderr();
  {
    ProgressBar bar("bag", ProgressBar::terminal());
    EXPECT_FALSE(bar.enabled());
    bar.update(0.5, "half");
    bar.finish();
  }
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  testing::internal::CaptureStderr();
  {
    ProgressBar bar("bag", true);  // forced on: draws and ends its line
    bar.update(0.25, "a quarter");
  }
  const std::string drawn = testing::internal::GetCapturedStderr();
  EXPECT_NE(drawn.find("bag [##########"), std::string::npos) << drawn;
  EXPECT_NE(drawn.find(" 25.0 %  a quarter"), std::string::npos) << drawn;
  EXPECT_EQ(drawn.back(), '\n');
}
