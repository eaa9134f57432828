#include "recording_input.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cubed/shm/layout.hpp>

#include "logfmt/raw_log.hpp"
#include "reader.hpp"
#include "record_csv.hpp"

namespace cubed::mcap {
namespace {

shm::RingSample sample_of(const nlohmann::json& j) {
  shm::RingSample s{};
  shm::State& st = s.state;
  st.sample_seq = j.at("sample_seq").get<uint64_t>();
  st.edge_time_ns = j.at("edge_time_ns").get<int64_t>();
  st.publish_time_ns = j.at("publish_time_ns").get<int64_t>();
  st.phi = j.at("phi_rad").get<double>();
  st.phi_dot = j.at("phi_dot_rad_s").get<double>();
  st.phi_ddot = j.at("phi_ddot_rad_s2").get<double>();
  st.theta = j.at("theta_rad").get<double>();
  st.status = j.at("status").get<uint32_t>();
  st.missed_edges = j.at("missed_edges").get<uint32_t>();
  st.wheel_speed_rad_s = j.at("wheel_speed_rad_s").get<double>();
  st.motor_torque_nm = j.at("motor_torque_nm").get<double>();
  const nlohmann::json& raw = j.at("raw");
  for (int k = 0; k < 2; ++k)
    for (int a = 0; a < 6; ++a)  // the raw-log CSV's column names, /cube/state's raw keys (clients/topics)
      s.raw[k][a] = raw.at(std::string(logfmt::kRawColumns[1 + 6 * k + a])).get<int16_t>();
  return s;
}

}  // namespace

std::unique_ptr<std::istream> open_recording(const std::string& path) {
  if (!is_mcap(path)) {
    auto csv = std::make_unique<std::ifstream>(path, std::ios::binary);
    if (!*csv) return nullptr;
    return csv;
  }
  std::ostringstream rows;
  cubestat::RecordCsvWriter csv(rows);
  uint64_t samples = 0;
  read_messages(path, [&](const MessageView& m) {
    if (m.topic != "/cube/state") return;
    try {
      csv.write(sample_of(nlohmann::json::parse(m.data)));
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(fmt::format("{}: /cube/state message {} (log time {} ns) is not a cubed sample: {}",
                                           path, m.sequence, m.log_time_ns, e.what()));
    }
    ++samples;
  });
  if (samples == 0)
    throw std::runtime_error(fmt::format("{}: an MCAP file without /cube/state samples: record with "
                                         "`cubestat --record FILE.mcap`", path));
  return std::make_unique<std::istringstream>(rows.str());
}

}  // namespace cubed::mcap
