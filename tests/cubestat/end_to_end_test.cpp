// cubestat against the real service: `cubed` on the simulated cube (config/sim.toml, fake
// LSM9DS0 bus, timerfd data-ready) publishing into its own segment. Asserts what holds on a
// loaded CI machine without real-time priority: samples arrive, the recorder gets a
// consecutive run of them with nothing lost, the rate is roughly 200 Hz, and when the
// service exits the segment is gone (exit status 2). And a data-ready line that never fires is
// not called healthy.
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "fixed_segment.hpp"
#include "subprocess.hpp"

namespace cubed::cubestat::test {
namespace {

using namespace std::chrono_literals;

TEST(CubestatEndToEnd, ReadsAndRecordsTheRealService) {
  const std::string name = unique_name("e2e");
  boost::interprocess::shared_memory_object::remove(name.c_str());
  Child cubed(CUBED_SERVICE_BINARY, {"--config", CUBED_SIM_CONFIG, "--shm", name, "--allow-non-rt", "--cycles", "2000"});

  // Up within 10 s: a segment with a sample (exit status 0 or 1, not 2).
  nlohmann::json first;
  for (int i = 0; i < 100; ++i) {
    const Output o = run({"--shm", name, "--once", "--json"});
    if (o.exit_status != 2) {
      first = nlohmann::json::parse(o.out);
      if (!first.at("seq").is_null()) break;
    }
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_TRUE(first.is_object() && !first.at("seq").is_null()) << "cubed did not come up: " << cubed.finish(5000).err;
  EXPECT_EQ(first.at("writer").at("period_ns"), 5'000'000);
  EXPECT_EQ(first.at("writer").at("flags").at(0), "simulated");

  const std::string path =
      std::string(std::getenv("CUBED_BINARY_DIR") ? std::getenv("CUBED_BINARY_DIR") : "/tmp") + "/cubestat_e2e.csv";
  const Output rec = run({"--shm", name, "--record", path, "--samples", "400", "--poll", "0.5"}, 30'000);
  EXPECT_EQ(rec.exit_status, 0) << rec.err;
  EXPECT_NE(rec.err.find("recorded 400 samples"), std::string::npos) << rec.err;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.substr(0, 5), "t_ns,");
  // The seq column by name: the drive columns follow it.
  std::size_t seq_column = 0;
  for (std::size_t p = 0; p < line.find(",seq,"); p = line.find(',', p) + 1) ++seq_column;
  ASSERT_NE(line.find(",seq,"), std::string::npos) << line;
  const auto field = [](const std::string& row, std::size_t column) {
    std::size_t p = 0;
    for (std::size_t c = 0; c < column; ++c) p = row.find(',', p) + 1;
    return row.substr(p, row.find(',', p) - p);
  };
  uint64_t expected = 0, rows = 0;
  int64_t last_t = 0;
  while (std::getline(in, line)) {
    const uint64_t seq = std::stoull(field(line, seq_column));
    const int64_t t = std::stoll(line.substr(0, line.find(',')));
    if (rows > 0) {
      EXPECT_EQ(seq, expected) << "consecutive sample_seq";
      EXPECT_GT(t, last_t) << "edge times increase";
    }
    expected = seq + 1;
    last_t = t;
    ++rows;
  }
  EXPECT_EQ(rows, 400U);
  std::remove(path.c_str());

  // Rate from the sample_seq advance over 1 s: loose bounds around 200 Hz.
  const Output lines = run({"--shm", name, "--json", "1", "2"});
  const auto nl = lines.out.find('\n');
  ASSERT_NE(nl, std::string::npos) << lines.out << lines.err;
  const auto second = nlohmann::json::parse(lines.out.substr(nl + 1));
  ASSERT_FALSE(second.at("rate_hz").is_null());
  EXPECT_GT(second.at("rate_hz").get<double>(), 100.0);
  EXPECT_LT(second.at("rate_hz").get<double>(), 300.0);

  const Output done = cubed.finish(60'000);
  EXPECT_EQ(done.exit_status, 0) << done.err;
  const Output after = run({"--shm", name, "--once"});
  EXPECT_EQ(after.exit_status, 2) << "the service removed its segment: " << after.out;
}

// The dead data-ready line of a bring-up, on the real service: every edge lost (as a wrong
// [data_ready] line or a broken wire loses them), set by a drop-in as an operator would. cubed
// polls and publishes valid samples; `cubestat --once` must not call that healthy.
TEST(CubestatEndToEnd, ADeadDataReadyLineIsNotHealthy) {
  const std::string name = unique_name("deadline");
  boost::interprocess::shared_memory_object::remove(name.c_str());
  const std::string dir =
      std::string(std::getenv("CUBED_BINARY_DIR") ? std::getenv("CUBED_BINARY_DIR") : "/tmp") + "/cubestat_dead_line";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir + "/cubed.toml.d");
  std::filesystem::copy_file(CUBED_SIM_CONFIG, dir + "/cubed.toml");
  std::ofstream(dir + "/cubed.toml.d/90-dead-line.toml") << "[data_ready]\ndrop_every_nth = 1\n";
  Child cubed(CUBED_SERVICE_BINARY, {"--config", dir + "/cubed.toml", "--shm", name, "--allow-non-rt", "--cycles", "1000"});
  nlohmann::json seen;
  int status = -1;
  for (int i = 0; i < 100; ++i) {  // until 40 samples are in the ring
    const Output o = run({"--shm", name, "--once", "--json"});
    if (o.exit_status != 2) {
      seen = nlohmann::json::parse(o.out);
      status = o.exit_status;
      if (!seen.at("seq").is_null() && seen.at("seq").get<uint64_t>() > 60) break;
    }
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_TRUE(seen.is_object() && !seen.at("seq").is_null()) << "cubed did not come up: " << cubed.finish(5000).err;
  EXPECT_TRUE(seen.at("valid").get<bool>()) << seen.dump() << ": the polled samples are good ones";
  EXPECT_EQ(seen.at("verdict"), "POLLED") << seen.dump();
  EXPECT_EQ(status, 1) << seen.dump();
  EXPECT_GT(seen.at("recent").at("polled").get<int>(), 20) << seen.dump();
  const Output watch = run_in_pty({"--shm", name, "--watch"}, 600, SIGINT);
  EXPECT_NE(watch.out.find("NO DATA-READY EDGES"), std::string::npos) << watch.out << watch.err;
  cubed.finish(60'000);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cubed::cubestat::test
