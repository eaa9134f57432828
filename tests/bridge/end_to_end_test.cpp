// cube-bridge against the real service, seen through Foxglove's own client library
// (@foxglove/ws-protocol from npm, run with Node: foxglove_client.js). cubed runs on the
// simulated cube (config/sim.toml) in its own segment; the bridge listens on a free loopback
// port. Skipped, saying why, when Node or the npm packages are not there (the fixture
// bridge_npm_install puts them into the build tree's node_modules).
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <atomic>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <sys/socket.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bridge_process.hpp"
#include "raw_ws_client.hpp"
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

// A line of /proc/<pid>/status in KiB: "VmRSS" (resident now) or "VmHWM" (the most resident).
long status_kib(pid_t pid, const std::string& key) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + ":", 0) == 0) return std::stol(line.substr(key.size() + 1));
  return -1;
}
long rss_kib(pid_t pid) { return status_kib(pid, "VmRSS"); }

class BridgeEndToEnd : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const std::string why = why_no_node(); !why.empty()) GTEST_SKIP() << why;
    ::setenv("NODE_PATH", (binary_dir() + "/node_modules").c_str(), 1);
    name_ = "/cubed.test." + std::to_string(::getpid()) + ".bridge";
    cubed_ = std::make_unique<Child>(CUBED_SERVICE_BINARY,
                                     std::vector<std::string>{"--config", CUBED_SIM_CONFIG, "--shm", name_, "--allow-non-rt"});
    ASSERT_TRUE(wait_until_publishing(name_, cubed_->pid())) << "cubed did not come up: " << cubed_->finish(5000).err;
    std::string config = CUBED_BRIDGE_CONFIG;
    if (queue_messages_ > 0) {  // a shorter queue than the shipped one: drops come sooner
      config = own_config_ = binary_dir() + "/bridge_e2e_" + std::to_string(::getpid()) + ".toml";
      std::ofstream(config) << "[server]\nqueue_messages = " << queue_messages_ << "\n";
    }
    bridge_ = std::make_unique<Child>(CUBE_BRIDGE_BINARY, std::vector<std::string>{
        "--config", config, "--shm", name_, "--listen", "127.0.0.1:0"});
    url_ = wait_until_serving(*bridge_);
    ASSERT_FALSE(url_.empty());
  }

  void TearDown() override {
    if (bridge_) stop_bridge(*bridge_);
    if (cubed_) (void)stop(*cubed_, 20'000);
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

// A hostile client on its own thread, from `start` on (its requests each under 64 KiB, a frame
// the bridge reads; a closed connection is opened again after 20 ms, as an attacker would):
//   0 - 1.5 s  reading: one valid subscription per channel, then requests of 2000 repeated
//              subscription ids and requests whose "op" is 60,000 characters long
//   1.5 - 4 s  reading: requests of 2000 fresh subscription ids to /cube/state each (at most
//              300,000 ids in all)
//   4 s -      stops reading, stays connected, and goes on with fresh ids and long ops
// Its receive buffer is 4 KiB, so the kernel holds little for it once it stops reading.
class HostileClient {
 public:
  static constexpr int kIdsPerRequest = 2000;
  static constexpr uint32_t kMaxFreshIds = 300'000;

  HostileClient(std::string url, std::chrono::steady_clock::time_point start)
      : url_(std::move(url)), start_(start), thread_([this] { run(); }) {}
  ~HostileClient() { stop(); }

  void stop() {
    {
      std::lock_guard lock(m_);
      stop_ = true;
      if (current_ != nullptr) current_->shutdown();
    }
    if (thread_.joinable()) thread_.join();
  }
  [[nodiscard]] int connects() const { return connects_.load(); }
  [[nodiscard]] int requests() const { return requests_.load(); }

 private:
  static std::string subscribe(uint32_t first_id, uint32_t step) {
    std::string s = R"({"op":"subscribe","subscriptions":[)";
    for (int i = 0; i < kIdsPerRequest; ++i)
      s += (i ? "," : "") + std::string(R"({"id":)") + std::to_string(first_id + step * i) + R"(,"channelId":1})";
    return s + "]}";
  }

  void run() {
    const std::string repeated = subscribe(1, 0);
    const std::string long_op = R"({"op":")" + std::string(60'000, 'x') + R"("})";
    uint32_t next_id = 100;
    while (!stop_) {
      try {
        RawWsClient c(url_, 4096);
        {
          std::lock_guard lock(m_);
          if (stop_) break;
          current_ = &c;
        }
        ++connects_;
        std::atomic<bool> reading{seconds() < 4.0};
        std::thread reader([&] {
          char buf[65536];
          while (reading && ::recv(c.fd(), buf, sizeof buf, 0) > 0) {
          }
        });
        bool ok = c.send_text(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1},{"id":2,"channelId":2},)"
                              R"({"id":3,"channelId":3},{"id":4,"channelId":4}]})");
        for (int n = 0; ok && !stop_; ++n) {
          const double t = seconds();
          const bool fresh = t >= 1.5 && next_id < kMaxFreshIds && n % 2 == 0;
          if (t >= 4.0) reading = false;
          if (fresh) {
            ok = c.send_text(subscribe(next_id, 1));
            next_id += kIdsPerRequest;
          } else {
            ok = c.send_text(t < 1.5 && n % 2 == 0 ? repeated : long_op);
          }
          if (ok) ++requests_;
        }
        reading = false;
        {
          std::lock_guard lock(m_);
          c.shutdown();
          current_ = nullptr;
        }
        reader.join();
      } catch (const std::exception&) {
        // Refused or failed: try again, as an attacker would.
      }
      std::this_thread::sleep_for(20ms);
    }
  }

  [[nodiscard]] double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  std::string url_;
  std::chrono::steady_clock::time_point start_;
  std::mutex m_;
  RawWsClient* current_ = nullptr;  // under m_
  std::atomic<bool> stop_{false};
  std::atomic<int> connects_{0};
  std::atomic<int> requests_{0};
  std::thread thread_;  // last: started once every member it uses exists
};

// Two hostile clients (above) beside one Foxglove client: the bridge's memory stays within a
// bound of its idle size, and the Foxglove client still gets the state stream, nearly whole.
TEST_F(BridgeEndToEnd, HostileClientsFloodingAndNotReadingLeaveMemoryAndTheStateStreamBounded) {
  std::this_thread::sleep_for(1s);  // idle: polling, no client
  const pid_t pid = bridge_->pid();
  const long idle_rss = rss_kib(pid);
  const long idle_hwm = status_kib(pid, "VmHWM");
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::unique_ptr<HostileClient>> hostile;
  for (int i = 0; i < 2; ++i) hostile.push_back(std::make_unique<HostileClient>(url_, start));
  long rss_max = idle_rss;
  bool runaway = false;
  const json reports = run_clients(8, 1, -1, [&] {
    (void)bridge_->wait_for_stderr("\x01", 1);  // keeps the bridge's log pipe from filling
    const long rss = rss_kib(pid);
    rss_max = std::max(rss_max, rss);
    if (rss > idle_rss + 512 * 1024 && !runaway) {  // spare the machine: the test has failed anyway
      runaway = true;
      for (auto& h : hostile) h->stop();
    }
  });
  const long hwm = status_kib(pid, "VmHWM");
  int connects = 0, requests = 0;
  for (auto& h : hostile) {
    h->stop();
    connects += h->connects();
    requests += h->requests();
  }
  ASSERT_TRUE(reports.is_array() && reports.size() == 1) << reports.dump();
  const json& r = reports[0];
  // Lost: skipped in the stream, or published but still not delivered when the client ended.
  const Output o = run({"--shm", name_, "--once", "--json"});
  const double period_ns = json::parse(o.out, nullptr, false)["writer"]["period_ns"].get<double>();
  const double received = r["received"].get<double>();
  const double missed = r["missed"].get<double>();
  const double behind = r["lagAtEndNs"].is_number() ? std::floor(r["lagAtEndNs"].get<double>() / period_ns) : 0.0;
  const double loss = received > 0 ? (missed + behind) / (received + missed + behind) : 1.0;
  const json bridge = r["lastStatus"].is_object() ? r["lastStatus"]["bridge"] : json::object();
  std::printf("hostile clients: %d connections, %d requests; cube-bridge memory: idle RSS %ld KiB, HWM %ld KiB; "
              "under attack RSS at most %ld KiB, HWM %ld KiB (+%ld KiB)\n",
              connects, requests, idle_rss, idle_hwm, rss_max, hwm, hwm - idle_hwm);
  std::printf("Foxglove client: %.0f state messages, %.0f skipped, %.0f not delivered at its end (%.3f %% lost), "
              "%.1f messages/s; bridge counters %s\n",
              received, missed, behind, 100.0 * loss, r["rateHz"].get<double>(), bridge.dump().c_str());
  EXPECT_FALSE(runaway) << "the bridge's RSS grew by more than 512 MiB";
  // The bounds per client (--help) come to ~1.2 MiB for each of these three clients.
  EXPECT_LT(hwm - idle_hwm, 8 * 1024) << "VmHWM grew by more than 8 MiB";
  EXPECT_LT(loss, 0.01) << "the Foxglove client missed more than 1 % of the samples";
  EXPECT_GE(r["rateHz"].get<double>(), 180.0) << "the Foxglove client was starved of the 200 Hz state";
  EXPECT_GT(bridge.value("requests_refused", 0), 0) << "no refused request counted";
  // Not reading and still sending: its unread replies reach their bound, and it is closed.
  EXPECT_GT(bridge.value("clients_disconnected", 0), 0) << "no hostile client disconnected";
}

}  // namespace
}  // namespace cubed::bridge::test
