// --record FILE.mcap: the same samples as the CSV recording, on cube-bridge's topics, read back
// by Foxglove's own MCAP reader (@mcap/core, tests/mcap/mcap_read.js): every message, no gap in
// the sample numbers, the summary's counts equal to what was read, every schema a valid JSON
// Schema that every message passes, the CRCs right, seeking by the index; for each compression.
// The offline tools read an MCAP recording as the CSV rows of the same samples: byte for byte
// the CSV recording, so cube-replay and cubeid give the same output on either.
#include <time.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "fixed_segment.hpp"
#include "recording_input.hpp"
#include "subprocess.hpp"
#include "topics.hpp"

namespace cubed::cubestat::test {
namespace {

using nlohmann::json;

Output run_tool(const std::string& binary, const std::vector<std::string>& args) {
  Child c(binary, args);
  return c.finish(60'000);
}

std::string text_of(std::istream& in) {
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return text_of(in);
}

std::string temp_path(const std::string& what, const std::string& ext) {
  const char* bin = std::getenv("CUBED_BINARY_DIR");
  return std::string(bin ? bin : "/tmp") + "/cubestat_" + what + "_" + std::to_string(::getpid()) + ext;
}

// Runs mcap_read.js on the file; empty when Node or the npm packages are missing (the reason in `why`).
std::optional<json> read_with_mcap_core(const std::string& path, bool dump, std::string& why) {
  const std::string modules = std::string(CUBED_NODE_MODULES);
  if (!std::filesystem::exists(modules + "/@mcap/core/package.json")) {
    why = "no @mcap/core in " + modules + " (tests/mcap/npm_install.sh could not install it)";
    return std::nullopt;
  }
  const std::string out = path + ".read.json";
  const std::string cmd = "CUBED_NODE_MODULES='" + modules + "' '" + CUBED_NODE + "' '" + CUBED_MCAP_READ + "' '" +
                          path + "'" + (dump ? " --dump-state" : "") + " > '" + out + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  if (rc != 0) {
    ADD_FAILURE() << "mcap_read.js failed on " << path << ": " << text.str();
    return std::nullopt;
  }
  return json::parse(text.str());
}

void publish_at_200_hz(shm::SegmentWriter& w, uint64_t samples, int64_t first_edge) {
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (uint64_t seq = 1; seq <= samples; ++seq) {
    publish_sample(w, seq, first_edge + static_cast<int64_t>(seq - 1) * kGrid);
    next.tv_nsec += kGrid;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
}

// One writer at 200 Hz, four recorders at once: CSV and MCAP with each compression. Each
// MCAP file holds samples 1..N exactly once on /cube/state, with the values the CSV holds.
TEST(CubestatMcapRecord, EveryCompressionReadsBackWholeWithFoxglovesReader) {
  constexpr uint64_t kSamples = 1200;  // 6 s: six chunks of a second
  FixedSegment seg("mcap", kGrid, /*samples=*/0);
  const std::array<std::string, 3> compressions = {"zstd", "lz4", "none"};
  std::vector<std::string> paths;
  std::vector<std::unique_ptr<Child>> children;
  for (const std::string& c : compressions) {
    paths.push_back(temp_path("mcap_" + c, ".mcap"));
    children.push_back(std::make_unique<Child>(std::vector<std::string>{
        "--shm", seg.name, "--record", paths.back(), "--samples", std::to_string(kSamples), "--compression", c}));
  }
  const std::string csv = temp_path("mcap_twin", ".csv");
  children.push_back(std::make_unique<Child>(
      std::vector<std::string>{"--shm", seg.name, "--record", csv, "--samples", std::to_string(kSamples)}));
  for (auto& c : children) ASSERT_TRUE(c->wait_for_stderr("recording ", 10'000)) << c->finish().err;
  const int64_t first_edge = shm::monotonic_ns();
  publish_at_200_hz(seg.writer, kSamples, first_edge);
  for (std::size_t i = 0; i < children.size(); ++i) {
    const Output o = children[i]->finish(30'000);
    EXPECT_EQ(o.exit_status, 0) << o.err;
    EXPECT_NE(o.err.find("recorded 1200 samples (seq 1..1200)"), std::string::npos) << o.err;
    EXPECT_NE(o.err.find("lost 0 "), std::string::npos) << o.err;
    if (i < compressions.size()) std::printf("%s: %ju bytes for %ju samples\n", compressions[i].c_str(),
                                             static_cast<uintmax_t>(std::filesystem::file_size(paths[i])),
                                             static_cast<uintmax_t>(kSamples));
  }

  for (std::size_t i = 0; i < compressions.size(); ++i) {
    SCOPED_TRACE(compressions[i]);
    std::string why;
    const std::optional<json> r = read_with_mcap_core(paths[i], i == 0, why);
    if (!r && !why.empty()) GTEST_SKIP() << why;
    ASSERT_TRUE(r);
    const json& stats = (*r)["indexed"]["statistics"];
    ASSERT_TRUE(stats.is_object()) << r->dump();
    const json& state = (*r)["topics"]["/cube/state"];
    EXPECT_EQ(state["count"], kSamples);
    EXPECT_EQ(state["seq_first"], 1);
    EXPECT_EQ(state["seq_last"], kSamples);
    EXPECT_EQ(state["seq_gaps"], 0);
    // The summary's counts are what was read, per topic and in all; the stream agrees.
    uint64_t read_in_all = 0;
    for (const auto& [topic, t] : (*r)["topics"].items()) {
      EXPECT_EQ(stats["channel_message_counts"][topic], t["count"]) << topic;
      read_in_all += t["count"].get<uint64_t>();
    }
    EXPECT_EQ(stats["message_count"], read_in_all);
    EXPECT_EQ((*r)["stream"]["messages"], read_in_all);
    EXPECT_TRUE((*r)["stream"]["done"].get<bool>()) << "the stream reader reached the footer, every CRC right";
    EXPECT_GT((*r)["topics"]["/cube/status"]["count"].get<uint64_t>(), 0U) << "the 1 Hz status topic";
    // Every topic cube-bridge serves, with its very schema (so docs/foxglove-layout.json, whose
    // paths bridge_protocol_test checks against those schemas, shows a recording as the live
    // cube), each schema valid, every message valid against it.
    ASSERT_EQ((*r)["schemas"].size(), topics::channel_infos().size());
    for (const topics::ChannelInfo& c : topics::channel_infos()) {
      const std::string& topic = c.topic;
      ASSERT_TRUE((*r)["schemas"].contains(topic)) << topic;
      EXPECT_EQ((*r)["schemas"][topic]["text"], c.schema) << topic;
      EXPECT_EQ((*r)["schemas"][topic]["name"], c.schema_name) << topic;
      EXPECT_TRUE((*r)["schemas"][topic]["ok"].get<bool>()) << topic << ": " << (*r)["schemas"][topic].dump();
      EXPECT_EQ((*r)["schemas"][topic]["encoding"], "jsonschema");
      EXPECT_EQ((*r)["schemas"][topic]["message_encoding"], "json");
    }
    EXPECT_TRUE((*r)["invalid"].empty()) << (*r)["invalid"].dump();
    // Chunked (a second each), compressed as asked, indexed: a one-second window reads alone.
    EXPECT_GE(stats["chunk_count"].get<int>(), 5);
    EXPECT_EQ((*r)["indexed"]["chunk_indexes"], stats["chunk_count"]);
    EXPECT_EQ((*r)["indexed"]["compression"], json::array({compressions[i] == "none" ? "" : compressions[i]}));
    EXPECT_GT((*r)["indexed"]["seek"]["messages"].get<int>(), 150);
    EXPECT_LT((*r)["indexed"]["seek"]["messages"].get<int>(), 300);
    EXPECT_EQ((*r)["indexed"]["seek"]["outside"], 0);
    ASSERT_EQ((*r)["indexed"]["metadata"].size(), 1U);
    EXPECT_EQ((*r)["indexed"]["metadata"][0]["metadata"]["segment"], seg.name);

    if (i == 0) {  // the samples' values, as the CSV twin holds them (record_test checks the CSV)
      const json& samples = (*r)["state_samples"];
      ASSERT_EQ(samples.size(), kSamples);
      for (uint64_t k = 0; k < kSamples; ++k) {
        const json& s = samples[k];
        const uint64_t seq = k + 1;
        ASSERT_EQ(s["sample_seq"], seq);
        EXPECT_EQ(s["log_time"], std::to_string(first_edge + static_cast<int64_t>(seq - 1) * kGrid));
        EXPECT_EQ(s["edge_time_ns"], first_edge + static_cast<int64_t>(seq - 1) * kGrid);
        EXPECT_EQ(s["phi_rad"].get<double>(), 1e-4 * static_cast<double>(seq));
        EXPECT_EQ(s["motor_torque_nm"].get<double>(), -1e-5 * static_cast<double>(seq));
        EXPECT_EQ(s["drive_fresh"], seq % 2 == 0);
        EXPECT_EQ(s["brake_holding"], seq % 3 == 0);
        const char* axes[] = {"ax", "ay", "az", "gx", "gy", "gz"};
        for (int sensor = 0; sensor < 2; ++sensor)
          for (int a = 0; a < 6; ++a)
            EXPECT_EQ(s["raw"][std::string("s") + char('1' + sensor) + "_" + axes[a]], fixed_raw(seq, sensor, a));
      }
    }
  }

  // The same samples for the offline tools, from either file.
  const std::string csv_text = file_text(csv);
  for (const std::string& p : paths) {
    const std::unique_ptr<std::istream> in = mcap::open_recording(p);
    ASSERT_TRUE(in);
    EXPECT_EQ(text_of(*in), csv_text) << p << ": its rows are not the CSV recording's";
  }
  const std::string est_csv = temp_path("est_csv", ".csv"), est_mcap = temp_path("est_mcap", ".csv");
  const Output replay_csv = run_tool(CUBE_REPLAY, {"--config", CUBED_SIM_CONFIG, "--in", csv, "--out", est_csv});
  const Output replay_mcap = run_tool(CUBE_REPLAY, {"--config", CUBED_SIM_CONFIG, "--in", paths[0], "--out", est_mcap});
  EXPECT_EQ(replay_csv.exit_status, 0) << replay_csv.err;
  EXPECT_EQ(replay_mcap.exit_status, 0) << replay_mcap.err;
  EXPECT_NE(replay_mcap.err.find("1200 samples"), std::string::npos) << replay_mcap.err;
  EXPECT_EQ(replay_mcap.err, replay_csv.err);
  EXPECT_EQ(file_text(est_mcap), file_text(est_csv)) << "cube-replay's estimates differ between the two files";
  EXPECT_GT(file_text(est_csv).size(), 1200U * 20);
  const Output id_csv = run_tool(CUBEID, {"fit", "--config", CUBED_SIM_CONFIG, "--no-write", "--in", csv});
  const Output id_mcap = run_tool(CUBEID, {"fit", "--config", CUBED_SIM_CONFIG, "--no-write", "--in", paths[0]});
  EXPECT_EQ(id_mcap.exit_status, id_csv.exit_status);
  EXPECT_EQ(id_mcap.out + id_mcap.err, id_csv.out + id_csv.err);
  // The fit's verdict on these (unphysical) samples, the same for both, not a complaint about the file.
  EXPECT_EQ(id_mcap.err.find(paths[0]), std::string::npos) << id_mcap.err;

  // Cut short (the machine lost power): the tools say so and name the file, never a silent half.
  const std::string cut = temp_path("mcap_cut", ".mcap");
  const std::string whole = file_text(paths[0]);
  std::ofstream(cut, std::ios::binary) << whole.substr(0, whole.size() / 2);
  try {
    (void)mcap::open_recording(cut);
    ADD_FAILURE() << "a truncated recording read without an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(cut), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  for (const std::string& p : paths) std::remove(p.c_str());
  for (const std::string& p : {csv, est_csv, est_mcap, cut}) std::remove(p.c_str());
}

TEST(CubestatMcapRecord, CompressionIsForMcapOnlyAndSaysSo) {
  const FixedSegment seg("mcap_usage");
  const Output o = run({"--shm", seg.name, "--record", temp_path("usage", ".csv"), "--compression", "lz4"});
  EXPECT_EQ(o.exit_status, 2);
  EXPECT_NE(o.err.find("--compression applies to an MCAP recording"), std::string::npos) << o.err;
  const Output bad = run({"--shm", seg.name, "--record", temp_path("usage", ".mcap"), "--compression", "gzip"});
  EXPECT_EQ(bad.exit_status, 2);
  EXPECT_NE(bad.err.find("gzip"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace cubed::cubestat::test
