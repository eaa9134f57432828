// cube-bridge against the real service, seen through Foxglove's own client library
// (@foxglove/ws-protocol from npm, run with Node: foxglove_client.js). cubed runs on the
// simulated cube (config/sim.toml) in its own segment; the bridge listens on a free loopback
// port. Skipped, saying why, when Node or the npm packages are not there (the fixture
// bridge_npm_install puts them into the build tree's node_modules).
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "subprocess.hpp"

namespace cubed::bridge::test {
namespace {

using cubed::cubestat::test::Child;
using cubed::cubestat::test::Output;
using cubed::cubestat::test::run;
using namespace std::chrono_literals;
using nlohmann::json;

bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

std::string binary_dir() { return std::getenv("CUBED_BINARY_DIR") ? std::getenv("CUBED_BINARY_DIR") : "/tmp"; }

// Node and the packages, or why not.
std::string why_no_node() {
  if (!exists(CUBED_NODE)) return "no Node.js (" CUBED_NODE "): install the Debian package nodejs";
  const std::string modules = binary_dir() + "/node_modules";
  for (const char* pkg : {"/@foxglove/ws-protocol/package.json", "/ws/package.json"})
    if (!exists(modules + pkg))
      return "no " + modules + pkg + ": `npm install --prefix " + binary_dir() +
             " @foxglove/ws-protocol ws` failed or npm is missing (see the bridge_npm_install test's output)";
  return {};
}

long rss_kib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

class BridgeEndToEnd : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const std::string why = why_no_node(); !why.empty()) GTEST_SKIP() << why;
    ::setenv("NODE_PATH", (binary_dir() + "/node_modules").c_str(), 1);
    name_ = "/cubed.test." + std::to_string(::getpid()) + ".bridge";
    cubed_ = std::make_unique<Child>(CUBED_SERVICE_BINARY,
                                     std::vector<std::string>{"--config", CUBED_SIM_CONFIG, "--shm", name_, "--allow-non-rt"});
    bool up = false;
    for (int i = 0; i < 100 && !up; ++i) {
      const Output o = run({"--shm", name_, "--once", "--json"});
      up = o.exit_status != 2 && !json::parse(o.out, nullptr, false).value("seq", json()).is_null();
      if (!up) std::this_thread::sleep_for(100ms);
    }
    ASSERT_TRUE(up) << "cubed did not come up: " << cubed_->finish(5000).err;
    std::string config = CUBED_BRIDGE_CONFIG;
    if (queue_messages_ > 0) {  // a shorter queue than the shipped one: drops come sooner
      config = own_config_ = binary_dir() + "/bridge_e2e_" + std::to_string(::getpid()) + ".toml";
      std::ofstream(config) << "[server]\nqueue_messages = " << queue_messages_ << "\n";
    }
    bridge_ = std::make_unique<Child>(CUBE_BRIDGE_BINARY, std::vector<std::string>{
        "--config", config, "--shm", name_, "--listen", "127.0.0.1:0"});
    ASSERT_TRUE(bridge_->wait_for_stderr("Foxglove WebSocket", 10'000)) << bridge_->stderr_so_far();
    const std::string& err = bridge_->stderr_so_far();
    const auto p = err.find("serving ws://");
    ASSERT_NE(p, std::string::npos) << err;
    url_ = err.substr(p + 8, err.find(' ', p + 8) - (p + 8));
  }

  void TearDown() override {
    if (bridge_) {
      bridge_->signal(SIGTERM);
      const Output b = bridge_->finish(10'000);
      EXPECT_EQ(b.exit_status, 0) << b.err;
      std::printf("cube-bridge's log:\n%s", b.err.c_str());
    }
    if (cubed_) {
      cubed_->signal(SIGTERM);
      (void)cubed_->finish(20'000);
    }
    if (!own_config_.empty()) std::remove(own_config_.c_str());
  }

  // Runs the Foxglove client for `seconds` (plus its 1 s warm-up); calls `meanwhile` every
  // 200 ms while it runs. Returns its per-client reports.
  json run_clients(int seconds, int clients, int stalled, const std::function<void()>& meanwhile) {
    const std::string out = binary_dir() + "/bridge_e2e_" + std::to_string(::getpid()) + ".json";
    Child node(CUBED_NODE, {CUBED_FOXGLOVE_CLIENT, url_, std::to_string(seconds), std::to_string(clients),
                            std::to_string(stalled), out});
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(seconds + 1);
    while (std::chrono::steady_clock::now() < end) {
      meanwhile();
      std::this_thread::sleep_for(200ms);
    }
    const Output o = node.finish(30'000);
    EXPECT_EQ(o.exit_status, 0) << o.err << o.out;
    std::ifstream in(out);
    std::stringstream text;
    text << in.rdbuf();
    std::remove(out.c_str());
    return json::parse(text.str(), nullptr, false);
  }

  int queue_messages_ = 0;  // 0: the shipped config's
  std::string own_config_;  // the shorter queue's config, removed at the end
  std::string name_;
  std::string url_;
  std::unique_ptr<Child> cubed_;
  std::unique_ptr<Child> bridge_;
};

void expect_full_rate(const json& r) {
  EXPECT_GE(r["rateHz"].get<double>(), 190.0) << "client " << r["index"];
  EXPECT_EQ(r["gaps"], 0) << "client " << r["index"] << ": sample_seq not consecutive";
  EXPECT_EQ(r["timestampMismatches"], 0) << "client " << r["index"] << ": timestamp is not the sample's edge time";
  EXPECT_EQ(r["errors"].size(), 0U) << r["errors"].dump();
  std::printf("client %d: %.1f messages/s, seq %s..%s, delay publish->receive p50 %.3f ms, p99 %.3f ms\n",
              r["index"].get<int>(), r["rateHz"].get<double>(), r["firstSeq"].dump().c_str(), r["lastSeq"].dump().c_str(),
              r["delayP50Ns"].get<double>() * 1e-6, r["delayP99Ns"].get<double>() * 1e-6);
}

TEST_F(BridgeEndToEnd, FoxgloveClientGetsEverySampleAsCubestatReadsIt) {
  std::vector<std::pair<uint64_t, double>> cubestat_reads;
  const json reports = run_clients(5, 1, -1, [&] {
    const Output o = run({"--shm", name_, "--once", "--json"});
    const json j = json::parse(o.out, nullptr, false);
    if (j.is_object() && !j["seq"].is_null()) cubestat_reads.emplace_back(j["seq"].get<uint64_t>(), j["phi_rad"].get<double>());
  });
  ASSERT_TRUE(reports.is_array() && reports.size() == 1) << reports.dump();
  const json& r = reports[0];
  EXPECT_EQ(r["subprotocol"], "foxglove.websocket.v1");
  ASSERT_TRUE(r["serverInfo"].is_object());
  EXPECT_EQ(r["serverInfo"]["name"], "cube-bridge");
  std::map<std::string, json> channels;
  for (const json& c : r["channels"]) channels[c["topic"]] = c;
  for (const char* topic : {"/cube/state", "/cube/jitter", "/cube/controller", "/cube/status"}) {
    ASSERT_TRUE(channels.count(topic)) << topic << " not advertised: " << r["channels"].dump();
    EXPECT_EQ(channels[topic]["encoding"], "json");
    EXPECT_EQ(channels[topic]["schemaEncoding"], "jsonschema");
    const json schema = json::parse(channels[topic]["schema"].get<std::string>(), nullptr, false);
    EXPECT_EQ(schema.value("type", ""), "object") << topic;
    EXPECT_TRUE(r["topics"].contains(topic)) << "no message on " << topic;
  }
  expect_full_rate(r);
  // Each of cubestat's reads during the run is, by sample_seq, exactly what Foxglove got.
  ASSERT_GE(cubestat_reads.size(), 5U);
  int compared = 0;
  for (const auto& [seq, phi] : cubestat_reads) {
    const auto got = r["phi"].find(std::to_string(seq));
    if (got == r["phi"].end()) continue;  // read before the client subscribed
    EXPECT_DOUBLE_EQ(got->get<double>(), phi) << "sample " << seq;
    ++compared;
  }
  EXPECT_GE(compared, 3) << "too few of cubestat's samples reached the client";
  ASSERT_TRUE(r["lastStatus"].is_object());
  EXPECT_EQ(r["lastStatus"]["bridge"]["ring_lost"], 0);
}

// A queue of 1 s of state, so the stalled client's drops start within the run.
class BridgeStalledClient : public BridgeEndToEnd {
 protected:
  BridgeStalledClient() { queue_messages_ = 200; }
};

TEST_F(BridgeStalledClient, EightClientsOneStalledTheOthersKeepFullRateMemoryBounded) {
  long rss_first = -1, rss_max = 0;
  const json reports = run_clients(8, 8, 7, [&] {
    const long rss = rss_kib(bridge_->pid());
    if (rss_first < 0) rss_first = rss;
    rss_max = std::max(rss_max, rss);
  });
  ASSERT_TRUE(reports.is_array() && reports.size() == 8) << reports.dump();
  for (const json& r : reports)
    if (!r["stalled"].get<bool>()) expect_full_rate(r);
  // The stalled one fell behind and its queue dropped (drop-oldest), which the others see.
  EXPECT_LT(reports[7]["received"].get<int>(), reports[0]["received"].get<int>() / 2);
  ASSERT_TRUE(reports[0]["lastStatus"].is_object()) << "no /cube/status message";
  EXPECT_GT(reports[0]["lastStatus"]["bridge"]["messages_dropped"].get<int>(), 0) << reports[0]["lastStatus"].dump();
  std::printf("cube-bridge RSS: %ld KiB at the start, %ld KiB at most\n", rss_first, rss_max);
  EXPECT_LT(rss_max - rss_first, 16 * 1024) << "RSS grew by more than 16 MiB";
  EXPECT_LT(rss_max, 64 * 1024) << "RSS above 64 MiB";
}

}  // namespace
}  // namespace cubed::bridge::test
