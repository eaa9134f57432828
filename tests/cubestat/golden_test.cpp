// Golden tests of every text output format on a segment with fixed values (fixed_segment.hpp):
// the table of --once and of interval mode, --hist, and the JSON lines. A mismatch writes
// the actual output next to the test binary (<name>.actual) for a diff.
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "fixed_segment.hpp"
#include "subprocess.hpp"

namespace cubed::cubestat::test {
namespace {

std::string golden(const std::string& file) {
  const char* src = std::getenv("CUBED_SOURCE_DIR");
  std::ifstream in(std::string(src ? src : ".") + "/tests/cubestat/golden/" + file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void expect_golden(const std::string& file, const std::string& actual) {
  const std::string expected = golden(file);
  EXPECT_EQ(expected, actual) << "golden file tests/cubestat/golden/" << file << " differs; actual written to "
                              << file << ".actual";
  if (expected != actual) std::ofstream(file + ".actual") << actual;
}

TEST(CubestatGolden, OnceTable) {
  const FixedSegment seg("once");
  const Output o = run({"--shm", seg.name, "--once"});
  EXPECT_EQ(o.exit_status, 0) << o.err;
  EXPECT_EQ(o.err, "");
  expect_golden("once.txt", o.out);
}

TEST(CubestatGolden, OnceTableWide) {
  const FixedSegment seg("wide");
  const Output o = run({"--shm", seg.name, "--once", "--wide"});
  EXPECT_EQ(o.exit_status, 0) << o.err;
  expect_golden("once_wide.txt", o.out);
}

// The default table fits an 80-column terminal: header and rows, healthy or not.
TEST(CubestatGolden, DefaultTableFitsEightyColumns) {
  const FixedSegment seg("eighty");
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--shm", seg.name, "--once"},
                                                std::vector<std::string>{"--shm", seg.name, "0.02", "3"}}) {
    const Output o = run(args);
    EXPECT_EQ(o.exit_status, 0) << o.err;
    std::istringstream lines(o.out);
    int n = 0;
    for (std::string line; std::getline(lines, line); ++n) EXPECT_LE(line.size(), 80U) << line;
    EXPECT_GE(n, 2);
  }
}

TEST(CubestatGolden, OnceTableWithWindowColumns) {
  const FixedSegment seg("window");
  const Output o = run({"--shm", seg.name, "--once", "--window", "0.5"});
  EXPECT_EQ(o.exit_status, 0) << o.err;
  expect_golden("once_window.txt", o.out);
}

// vmstat form: one header (stdout is a pipe, not a tty), then `count` lines. The first
// line's rate is over the ring window; the writer publishes nothing new, so later lines
// show 0 Hz from the sample_seq advance.
TEST(CubestatGolden, IntervalLines) {
  const FixedSegment seg("interval");
  const Output o = run({"--shm", seg.name, "0.05", "3"});
  EXPECT_EQ(o.exit_status, 0) << o.err;
  expect_golden("interval.txt", o.out);
}

// On a terminal the header repeats every 20 lines, as vmstat's does (through a pipe it is
// printed once: IntervalLines above).
TEST(CubestatGolden, HeaderRepeatsEveryTwentyLinesOnATerminal) {
  const FixedSegment seg("tty");
  const Output o = run_in_pty({"--shm", seg.name, "0.01", "45"}, 20'000, SIGINT);  // ends by itself
  EXPECT_EQ(o.exit_status, 0) << o.out;
  const std::string header = golden("once.txt").substr(0, golden("once.txt").find('\n'));
  std::size_t headers = 0, rows = 0;
  for (std::size_t p = o.out.find(header); p != std::string::npos; p = o.out.find(header, p + 1)) ++headers;
  for (std::size_t p = o.out.find(" V12     ok "); p != std::string::npos; p = o.out.find(" V12     ok ", p + 1))
    ++rows;
  EXPECT_EQ(headers, 3U) << "before lines 1, 21 and 41";
  EXPECT_EQ(rows, 45U);
}

TEST(CubestatGolden, HistogramText) {
  const FixedSegment seg("hist");
  const Output o = run({"--shm", seg.name, "--hist"});
  EXPECT_EQ(o.exit_status, 0) << o.err;
  std::string out = o.out;
  // The first line names the segment (unique per run); the golden holds a placeholder.
  const std::size_t pos = out.find(seg.name);
  ASSERT_NE(pos, std::string::npos);
  out.replace(pos, seg.name.size(), "SEGMENT");
  expect_golden("hist.txt", out);
}

TEST(CubestatGolden, StaleLineSaysSo) {
  FixedSegment seg("stale_line", /*period_ns=*/kGrid);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // > 2 periods without a publish
  const Output o = run({"--shm", seg.name, "--once"});
  EXPECT_EQ(o.exit_status, 1);
  EXPECT_NE(o.out.find(" STALE "), std::string::npos) << o.out;
}

TEST(CubestatGolden, JsonLinesOnePerInterval) {
  const FixedSegment seg("json_lines");
  const Output o = run({"--shm", seg.name, "--json", "0.05", "3"});
  EXPECT_EQ(o.exit_status, 0) << o.err;
  std::istringstream lines(o.out);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j.at("seq"), 400);
    if (n == 0) EXPECT_DOUBLE_EQ(j.at("rate_hz").get<double>(), 200.0);
    else EXPECT_DOUBLE_EQ(j.at("rate_hz").get<double>(), 0.0);
    ++n;
  }
  EXPECT_EQ(n, 3);
}

}  // namespace
}  // namespace cubed::cubestat::test
