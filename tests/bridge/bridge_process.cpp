#include "bridge_process.hpp"

#include <signal.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace cubed::bridge::test {

using cubestat::test::Child;
using cubestat::test::Output;
using nlohmann::json;

int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string wait_until_serving(Child& bridge) {
  if (!bridge.wait_for_stderr("Foxglove WebSocket", 10'000)) {
    ADD_FAILURE() << "cube-bridge does not serve: " << bridge.stderr_so_far();
    return {};
  }
  const std::string& err = bridge.stderr_so_far();
  const auto p = err.find("serving ws://");
  if (p == std::string::npos) {
    ADD_FAILURE() << "cube-bridge names no URL: " << err;
    return {};
  }
  return err.substr(p + 8, err.find(' ', p + 8) - (p + 8));
}

bool wait_until_publishing(const std::string& name, pid_t pid) {
  for (int i = 0; i < 100; ++i) {
    const Output o = cubestat::test::run({"--shm", name, "--once", "--json"});
    const json j = json::parse(o.out, nullptr, false);
    if (o.exit_status != 2 && j.is_object() && !j.value("seq", json()).is_null() && j["writer"]["pid"] == pid)
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

Output stop(Child& child, int timeout_ms) {
  child.signal(SIGTERM);
  return child.finish(timeout_ms);
}

void stop_bridge(Child& bridge, std::size_t log_tail) {
  const Output b = stop(bridge, 10'000);
  EXPECT_EQ(b.exit_status, 0) << b.err;
  const std::size_t from = log_tail < b.err.size() ? b.err.size() - log_tail : 0;
  if (from == 0)
    std::printf("cube-bridge's log:\n%s", b.err.c_str());
  else
    std::printf("cube-bridge's log (%zu bytes), its end:\n%s", b.err.size(), b.err.substr(from).c_str());
}

}  // namespace cubed::bridge::test
