// cube-bridge while the writers it reads are killed and restarted, with the real binaries:
// cubed on the simulated cube (config/sim.toml, the cube lying on a face), cube-balancer
// driving it, the bridge between them and a WebSocket client (raw_ws_client.hpp) subscribed to
// /cube/state, /cube/controller and /cube/status. A monitor must never show a dead controller
// as live: killed with -9, the controller is shown gone (motor_enabled unknown) at once, its
// restarted successor is followed; one stopped by SIGSTOP is late, not live; a killed and
// restarted cubed is shown gone, then its new segment is served.
#include <signal.h>
#include <sys/mman.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "bridge_process.hpp"
#include "raw_ws_client.hpp"
#include "subprocess.hpp"

namespace cubed::bridge::test {
namespace {

using cubed::cubestat::test::Child;
using namespace std::chrono_literals;
using nlohmann::json;

// Subscription ids chosen here: the channel's id + 10 (channels.hpp: 1 state, 3 controller, 4 status).
constexpr uint32_t kState = 1, kController = 3, kStatus = 4;

// The client's side: every message of the three channels, in order.
class Watcher {
 public:
  explicit Watcher(const std::string& url) : ws_(url) {
    (void)ws_.read(5000);  // serverInfo
    (void)ws_.read(5000);  // advertise
    EXPECT_TRUE(ws_.send_text(R"({"op":"subscribe","subscriptions":[{"id":11,"channelId":1},)"
                              R"({"id":13,"channelId":3},{"id":14,"channelId":4}]})"));
  }

  // The first message on `channel` within timeout_ms for which `match` holds (others are
  // kept as the channel's last), or nothing. `keep_going` runs about every 100 ms.
  std::optional<json> wait_for(uint32_t channel, const std::function<bool(const json&)>& match, int timeout_ms,
                               const std::function<void()>& keep_going = [] {}) {
    const int64_t end = now_ms() + timeout_ms;
    while (now_ms() < end) {
      keep_going();
      const auto m = ws_.read(100);
      if (!m) continue;
      const auto d = decode_message_data(*m);
      if (!d) continue;
      const json j = json::parse(d->payload, nullptr, false);
      const uint32_t c = d->subscription_id - 10;
      last_[c] = j;
      if (c == channel && match(j)) return j;
    }
    return std::nullopt;
  }
  [[nodiscard]] json last(uint32_t channel) const {
    const auto it = last_.find(channel);
    return it == last_.end() ? json() : it->second;
  }

 private:
  RawWsClient ws_;
  std::map<uint32_t, json> last_;
};

class BridgeWriterRestart : public ::testing::Test {
 protected:
  void SetUp() override {
    name_ = "/cubed.test." + std::to_string(::getpid()) + ".restart";
    start_cubed();
    bridge_ = std::make_unique<Child>(CUBE_BRIDGE_BINARY, std::vector<std::string>{
        "--config", CUBED_BRIDGE_CONFIG, "--shm", name_, "--listen", "127.0.0.1:0"});
    url_ = wait_until_serving(*bridge_);
    ASSERT_FALSE(url_.empty());
  }

  void TearDown() override {
    balancer_.reset();  // SIGKILL if still there: its channels are removed below
    if (bridge_) stop_bridge(*bridge_);
    if (cubed_) (void)stop(*cubed_, 20'000);
    for (const char* suffix : {"", ".command", ".controller", ".motor"}) ::shm_unlink((name_ + suffix).c_str());
  }

  void start_cubed() {
    cubed_ = std::make_unique<Child>(CUBED_SERVICE_BINARY,
                                     std::vector<std::string>{"--config", CUBED_SIM_CONFIG, "--shm", name_, "--allow-non-rt"});
    ASSERT_TRUE(wait_until_publishing(name_, cubed_->pid())) << "cubed did not come up: " << cubed_->finish(5000).err;
  }

  void start_balancer() {
    balancer_ = std::make_unique<Child>(CUBE_BALANCER_BINARY,
                                        std::vector<std::string>{"--config", CUBED_BALANCER_CONFIG, "--shm", name_});
  }

  // Keeps the children's log pipes from filling while the test waits.
  void pump() {
    for (Child* c : {cubed_.get(), bridge_.get(), balancer_.get()})
      if (c != nullptr) (void)c->wait_for_stderr("\x01", 1);
  }

  std::string name_;
  std::string url_;
  std::unique_ptr<Child> cubed_;
  std::unique_ptr<Child> bridge_;
  std::unique_ptr<Child> balancer_;
};

// The bridge's mappings of the segment and its channels (/proc/<pid>/maps): "perms path" each.
std::vector<std::string> shm_mappings(pid_t pid, const std::string& name) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/maps");
  std::vector<std::string> found;
  for (std::string line; std::getline(in, line);) {
    if (line.find("/dev/shm" + name) == std::string::npos) continue;
    std::istringstream f(line);
    std::string range, perms;
    f >> range >> perms;
    found.push_back(perms + " " + line.substr(line.find("/dev/shm")));
  }
  return found;
}

bool is_live_idle(const json& c) { return c["mode"] == "idle" && c["motor_enabled"] == false && c.value("live", true); }

TEST_F(BridgeWriterRestart, AKilledControllerIsShownGoneThenItsRestartedOneIsFollowed) {
  start_balancer();
  Watcher w(url_);
  const auto keep = [this] { pump(); };
  const auto first = w.wait_for(kController, is_live_idle, 10'000, keep);
  ASSERT_TRUE(first) << "no idle controller on /cube/controller: " << w.last(kController).dump();
  EXPECT_EQ(first->value("writer_pid", 0), balancer_->pid());
  EXPECT_EQ(first->value("writer", ""), "live");
  // Nothing a client sends can reach the cube: the bridge maps everything read-only.
  const auto maps = shm_mappings(bridge_->pid(), name_);
  EXPECT_GE(maps.size(), 4U) << "state, command, motor and controller not all mapped";
  for (const std::string& m : maps) EXPECT_EQ(m[1], '-') << "writable: " << m;

  // Started: the wheel spins up (the cube lies on a face), so the controller has the motor on.
  balancer_->signal(SIGUSR1);
  const auto on = w.wait_for(kController, [](const json& c) { return c["motor_enabled"] == true; }, 10'000, keep);
  ASSERT_TRUE(on) << "the started controller never had the motor on: " << w.last(kController).dump();

  // kill -9: its last status says "motor on" for ever; the bridge must not repeat it as live.
  const pid_t dead = balancer_->pid();
  balancer_->signal(SIGKILL);
  const int64_t killed = now_ms();
  EXPECT_EQ(balancer_->finish(5000).exit_status, 128 + SIGKILL);
  balancer_.reset();
  const auto gone = w.wait_for(kController, [](const json& c) { return c["motor_enabled"] != true; }, 3000, keep);
  ASSERT_TRUE(gone) << "3 s after kill -9 of the controller, /cube/controller still says (or last said) motor on: "
                    << w.last(kController).dump();
  std::printf("kill -9 of cube-balancer -> /cube/controller says %s after %lld ms\n", gone->value("mode", "?").c_str(),
              static_cast<long long>(now_ms() - killed));
  EXPECT_EQ(gone->value("writer", ""), "gone") << gone->dump();
  EXPECT_EQ(gone->value("live", true), false);
  EXPECT_EQ((*gone)["mode"], "gone");
  EXPECT_TRUE((*gone)["motor_enabled"].is_null()) << "a dead controller's motor state is unknown, not off";
  EXPECT_EQ(gone->value("writer_pid", 0), dead);
  EXPECT_NE((*gone)["reason"].get<std::string>().find("motor on"), std::string::npos)
      << "the reason does not tell the dead controller's last output: " << gone->dump();
  // And it stays so: messages keep coming (once a second), none of them live.
  const auto relive = w.wait_for(kController, [](const json& c) { return c.value("live", true); }, 1500, keep);
  EXPECT_FALSE(relive) << "the dead controller shown live again: " << relive->dump();

  // Restarted: the bridge opens the new channel and follows it.
  start_balancer();
  const int64_t restarted = now_ms();
  const auto next = w.wait_for(kController, is_live_idle, 5000, keep);
  ASSERT_TRUE(next) << "the restarted controller not followed within 5 s: " << w.last(kController).dump();
  std::printf("restarted cube-balancer followed after %lld ms\n", static_cast<long long>(now_ms() - restarted));
  EXPECT_EQ(next->value("writer_pid", 0), balancer_->pid());

  // Stopped by a signal (alive, but writing nothing): late, never live.
  balancer_->signal(SIGSTOP);
  const auto late = w.wait_for(kController, [](const json& c) { return !c.value("live", true); }, 3000, keep);
  balancer_->signal(SIGCONT);
  ASSERT_TRUE(late) << "a stopped controller still shown live: " << w.last(kController).dump();
  EXPECT_EQ(late->value("writer", ""), "late");
  EXPECT_TRUE((*late)["motor_enabled"].is_null());
  EXPECT_TRUE(w.wait_for(kController, is_live_idle, 3000, keep)) << "not live again after SIGCONT";

  // SIGTERM: a clean shutdown is shown as such.
  balancer_->signal(SIGTERM);
  EXPECT_EQ(balancer_->finish(10'000).exit_status, 0);
  balancer_.reset();
  const auto stopped = w.wait_for(kController, [](const json& c) { return c.value("writer", "") == "stopped"; }, 3000, keep);
  ASSERT_TRUE(stopped) << w.last(kController).dump();
  EXPECT_EQ(stopped->value("live", true), false);
  EXPECT_TRUE((*stopped)["motor_enabled"].is_null());
}

TEST_F(BridgeWriterRestart, AKilledCubedIsShownGoneThenItsRestartedSegmentIsServed) {
  Watcher w(url_);
  const auto keep = [this] { pump(); };
  const auto live = w.wait_for(kStatus, [](const json& s) { return s["liveness"] == "running"; }, 5000, keep);
  ASSERT_TRUE(live) << w.last(kStatus).dump();
  ASSERT_TRUE(w.wait_for(kState, [](const json&) { return true; }, 2000, keep));
  const uint64_t old_seq = w.last(kState)["sample_seq"].get<uint64_t>();

  cubed_->signal(SIGKILL);
  EXPECT_EQ(cubed_->finish(5000).exit_status, 128 + SIGKILL);
  // Its writer is live until its newest sample is 10 periods old (the monitors' rule), then gone.
  const auto gone = w.wait_for(kStatus, [](const json& s) { return s["writer"] != "live"; }, 3000, keep);
  ASSERT_TRUE(gone) << "3 s after kill -9 of cubed, /cube/status still says live: " << w.last(kStatus).dump();
  EXPECT_EQ(gone->value("writer", ""), "gone") << gone->dump();
  EXPECT_NE(gone->value("liveness", ""), "running") << gone->dump();

  start_cubed();
  const auto fresh = w.wait_for(kState, [&](const json& s) { return s["sample_seq"].get<uint64_t>() < old_seq; }, 10'000, keep);
  ASSERT_TRUE(fresh) << "the restarted cubed's samples not served within 10 s: " << w.last(kState).dump();
  const auto reopened = w.wait_for(kStatus, [](const json& s) { return s["liveness"] == "running"; }, 3000, keep);
  ASSERT_TRUE(reopened) << w.last(kStatus).dump();
  EXPECT_EQ((*reopened)["bridge"]["segment_reopens"], 1);
  EXPECT_EQ(reopened->value("writer", ""), "live");
}

}  // namespace
}  // namespace cubed::bridge::test
