// cube-bridge's per-client bounds, one at a time, against the real binary (no cubed needed:
// without a controller, /cube/controller says "none" once a second, which is traffic enough).
// The client is raw_ws_client.hpp, which sends what a Foxglove library would not.
#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <set>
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

int open_fds(pid_t pid) {
  DIR* d = ::opendir(("/proc/" + std::to_string(pid) + "/fd").c_str());
  if (d == nullptr) return -1;
  int n = 0;
  while (const dirent* e = ::readdir(d))
    if (e->d_name[0] != '.') ++n;
  ::closedir(d);
  return n;
}

std::string subscribe(uint32_t first_id, std::size_t count, uint32_t channel = 3) {
  std::string s = R"({"op":"subscribe","subscriptions":[)";
  for (std::size_t i = 0; i < count; ++i)
    s += (i ? "," : "") + std::string(R"({"id":)") + std::to_string(first_id + i) + R"(,"channelId":)" +
         std::to_string(channel) + "}";
  return s + "]}";
}

// The next status reply within timeout_ms (data messages skipped), or null.
json next_status(RawWsClient& c, int timeout_ms) {
  const int64_t end = now_ms() + timeout_ms;
  while (now_ms() < end) {
    const auto m = c.read(static_cast<int>(end - now_ms()));
    if (!m || !m->text) continue;
    json j = json::parse(m->data, nullptr, false);
    if (j.is_object() && j.value("op", "") == "status") {
      j["bytes"] = m->data.size();
      return j;
    }
  }
  return nullptr;
}

// `count` TCP connections to the bridge at url ("ws://127.0.0.1:PORT") that never speak: their
// descriptors, fewer (and a test failure) if one could not be made.
std::vector<int> connect_silently(const std::string& url, int count) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(std::stoul(url.substr(url.rfind(':') + 1))));
  ::inet_pton(AF_INET, "127.0.0.1", &addr.sin_addr);
  std::vector<int> fds;
  for (int i = 0; i < count; ++i) {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0 || ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      ADD_FAILURE() << "connection " << i + 1 << " of " << count << ": " << std::strerror(errno);
      if (fd >= 0) ::close(fd);
      break;
    }
    fds.push_back(fd);
  }
  return fds;
}

class BridgeClientBounds : public ::testing::Test {
 protected:
  void SetUp() override { start({}); }

  // prefix: a command that runs the bridge (e.g. prlimit and its options), or nothing.
  void start(const std::vector<std::string>& prefix) {
    name_ = "/cubed.test." + std::to_string(::getpid()) + ".bounds";  // no cubed: never there
    std::vector<std::string> args;
    if (!prefix.empty()) {
      args.assign(prefix.begin() + 1, prefix.end());
      args.emplace_back(CUBE_BRIDGE_BINARY);
    }
    for (const char* a : {"--config", CUBED_BRIDGE_CONFIG, "--shm", name_.c_str(), "--listen", "127.0.0.1:0"})
      args.emplace_back(a);
    bridge_ = std::make_unique<Child>(prefix.empty() ? std::string(CUBE_BRIDGE_BINARY) : prefix[0], args);
    url_ = wait_until_serving(*bridge_);
    ASSERT_FALSE(url_.empty());
  }

  void TearDown() override {
    if (bridge_) stop_bridge(*bridge_, 3000);
  }

  // A connected client past serverInfo and advertise.
  std::unique_ptr<RawWsClient> client() {
    auto c = std::make_unique<RawWsClient>(url_);
    for (int i = 0; i < 2; ++i) EXPECT_TRUE(c->read(5000)) << "no serverInfo/advertise";
    return c;
  }

  std::string name_;
  std::string url_;
  std::unique_ptr<Child> bridge_;
};

TEST_F(BridgeClientBounds, SubscriptionsBeyondTheBoundsAreRefusedWithOneShortReplyEach) {
  auto c = client();
  // 33 in one request: refused whole, one reply.
  ASSERT_TRUE(c->send_text(subscribe(100, 33)));
  const json whole = next_status(*c, 2000);
  ASSERT_TRUE(whole.is_object()) << "no reply to a request of 33 subscriptions";
  EXPECT_EQ(whole["level"], 2);
  EXPECT_NE(whole["message"].get<std::string>().find("33 subscriptions in one request, at most 32"), std::string::npos)
      << whole.dump();
  // A repeated id: the first taken, the repeat refused; a second request's 32 reach the bound.
  ASSERT_TRUE(c->send_text(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":3},{"id":1,"channelId":3}]})"));
  const json repeated = next_status(*c, 2000);
  ASSERT_TRUE(repeated.is_object());
  EXPECT_NE(repeated["message"].get<std::string>().find("subscription id 1 is in use"), std::string::npos)
      << repeated.dump();
  ASSERT_TRUE(c->send_text(subscribe(2, 32)));
  const json full = next_status(*c, 2000);
  ASSERT_TRUE(full.is_object());
  EXPECT_NE(full["message"].get<std::string>().find("at most 32 subscriptions per client"), std::string::npos)
      << full.dump();
  ASSERT_TRUE(c->send_text(subscribe(40, 2)));
  const json more = next_status(*c, 2000);
  ASSERT_TRUE(more.is_object());
  EXPECT_NE(more["message"].get<std::string>().find("at most 32 subscriptions per client (2 of 2 refused)"),
            std::string::npos)
      << more.dump();
  // A 60,000-character op: the reply quotes 40 bytes of it.
  ASSERT_TRUE(c->send_text(R"({"op":")" + std::string(60'000, 'x') + R"("})"));
  const json op = next_status(*c, 2000);
  ASSERT_TRUE(op.is_object());
  EXPECT_LT(op["bytes"].get<std::size_t>(), 200U) << op.dump().substr(0, 300);
  EXPECT_NE(op["message"].get<std::string>().find(std::string(40, 'x') + "...\""), std::string::npos);
  // No reply more than one per request.
  EXPECT_TRUE(next_status(*c, 500).is_null());
  // And exactly 32 subscriptions deliver: each /cube/controller message once per id 1..32.
  std::set<uint32_t> ids;
  const int64_t end = now_ms() + 2500;
  while (now_ms() < end)
    if (const auto m = c->read(100))
      if (const auto d = decode_message_data(*m)) ids.insert(d->subscription_id);
  EXPECT_EQ(ids.size(), 32U);
  EXPECT_EQ(*ids.begin(), 1U);
  EXPECT_EQ(*ids.rbegin(), 32U);
}

TEST_F(BridgeClientBounds, RequestsBeyondTheRateWaitTheirTurn) {
  auto c = client();
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(c->send_text(R"({"op":"getParameters"})"));
  // 40 at once, then 20 a second: within the first second at most 40 + 20 (and a little).
  int replies = 0;
  const int64_t sent = now_ms();
  while (now_ms() < sent + 1000)
    if (!next_status(*c, static_cast<int>(sent + 1000 - now_ms())).is_null()) ++replies;
  std::printf("100 requests sent at once: %d replies within 1 s\n", replies);
  EXPECT_GE(replies, 1);
  EXPECT_LE(replies, 40 + 20 + 10) << "the requests were not held to 20 a second";
  // All answered in the end: waiting, not dropping.
  while (replies < 100 && !next_status(*c, 4000).is_null()) ++replies;
  EXPECT_EQ(replies, 100);
}

// A flood of connections that never speak: the bridge holds at most max_clients + 8 of them,
// closes the rest at once, and serves a client again when they are gone.
TEST_F(BridgeClientBounds, AConnectionFloodHoldsABoundedNumberOfDescriptors) {
  const pid_t pid = bridge_->pid();
  const int idle = open_fds(pid);
  const std::vector<int> flood = connect_silently(url_, 200);
  ASSERT_EQ(flood.size(), 200U);
  std::this_thread::sleep_for(500ms);  // accepted by now (the listen backlog is the kernel's)
  const int held = open_fds(pid);
  std::printf("cube-bridge file descriptors: %d idle, %d with 200 silent connections\n", idle, held);
  EXPECT_LE(held - idle, 16 + 8 + 1) << "more than max_clients + 8 connections held";
  for (int fd : flood) ::close(fd);
  std::this_thread::sleep_for(500ms);
  auto c = client();  // served again
  EXPECT_TRUE(c->send_text(subscribe(1, 1)));
}

// Out of file descriptors (a low limit here), a failed accept is retried every 100 ms, told
// once: not a busy loop that floods the log.
TEST_F(BridgeClientBounds, OutOfDescriptorsTheAcceptIsRetriedNotSpun) {
  TearDown();
  start({"/usr/bin/prlimit", "--nofile=16:16", "--"});
  const std::vector<int> flood = connect_silently(url_, 30);
  ASSERT_EQ(flood.size(), 30U);
  for (int i = 0; i < 10; ++i) (void)bridge_->wait_for_stderr("\x01", 100);
  const std::string& err = bridge_->stderr_so_far();
  std::size_t lines = 0;
  for (std::size_t p = err.find("accept: "); p != std::string::npos; p = err.find("accept: ", p + 1)) ++lines;
  std::printf("accept failures logged in 1 s: %zu\n", lines);
  EXPECT_GE(lines, 1U) << "the limit was not reached: " << err;
  EXPECT_LE(lines, 2U) << "a failed accept spun and logged every time";
  for (int fd : flood) ::close(fd);
}

}  // namespace
}  // namespace cubed::bridge::test
