// cubestat: the operator's monitor of the cubed state segment. `cubestat --help` is its
// manual; every mode lives in its own file, this one only dispatches and maps errors to
// the documented exit status (2: usage or segment errors).
#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <cubed/shm/reader.hpp>
#include <cubed/shm/segment_error.hpp>

#include "options.hpp"
#include "recorder.hpp"
#include "segment_discovery.hpp"
#include "snapshot.hpp"
#include "stop_signal.hpp"
#include "table_mode.hpp"
#include "watch.hpp"

namespace cs = cubed::cubestat;

int main(int argc, char** argv) {
  int status = cs::kExitUsage;
  const std::optional<cs::Options> opt = cs::parse_options(argc, argv, status);
  if (!opt) return status;
  cs::install_stop_handlers();
  std::string name = opt->shm;
  try {
    if (!opt->shm_given) {
      const std::string config = opt->config.value_or(cs::kDefaultServiceConfig);
      if (opt->config && !std::filesystem::is_regular_file(config)) {
        throw std::runtime_error(config + ": no such file (--config: the service configuration naming the segment)");
      }
      if (std::filesystem::is_regular_file(config)) name = cs::segment_name_from_config(config).value_or(name);
    }
    cubed::shm::SegmentReader reader = cubed::shm::SegmentReader::open(name, opt->writer);
    if (opt->record) {
      cs::RecordOptions ro{*opt->record, opt->duration_s, opt->samples, opt->poll_s};
      ro.mcap = opt->record_mcap;
      ro.writer_user = opt->writer;
      ro.compression = cubed::mcap::parse_compression(opt->compression);
      return cs::run_record(reader, ro);
    }
    if (opt->watch) {
      cs::WatchOptions w;
      w.window_ns = static_cast<int64_t>(std::llround(opt->window_s * 1e9));
      w.wide = opt->wide;
      w.writer_user = opt->writer;
      return cs::run_watch(reader, w);
    }
    if (opt->hist) return cs::run_hist(reader, *opt);
    if (opt->channels) return cs::run_channels(reader, *opt);
    return cs::run_table(reader, *opt);
  } catch (const cubed::shm::SegmentError& e) {
    const std::string what = e.what();
    const bool abi = what.find("ABI version") != std::string::npos || what.find("size is") != std::string::npos;
    fmt::print(stderr, "cubestat: {}{}\n", what,
               abi ? "; cubestat and cubed come from different builds: install matching versions" : "");
    if (cs::segment_missing(name)) {
      // Perhaps the service runs under another name: say which cubed segments exist.
      const std::vector<cs::FoundSegment> found = cs::find_segments();
      if (found.empty()) fmt::print(stderr, "cubestat: no cubed segment exists on this machine\n");
      constexpr std::size_t kShown = 8;
      for (std::size_t i = 0; i < found.size() && i < kShown; ++i) {
        fmt::print(stderr, "cubestat: a cubed segment exists: {} (writer {}, pid {}); cubestat --shm {}\n",
                   found[i].name, found[i].state, found[i].pid, found[i].name);
      }
      if (found.size() > kShown) {
        const auto dead = std::count_if(found.begin() + kShown, found.end(), [](const cs::FoundSegment& f) { return f.gone; });
        fmt::print(stderr, "cubestat: ... and {} more in /dev/shm ({} of them left by writers that are dead)\n",
                   found.size() - kShown, dead);
      }
    }
    return cs::kExitUsage;
  } catch (const std::exception& e) {
    fmt::print(stderr, "cubestat: {}\n", e.what());
    return cs::kExitUsage;
  }
}
