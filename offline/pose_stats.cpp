#include "offline/pose_stats.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "lsm9ds0/decode.hpp"

namespace cubed::offline {

PoseStats pose_stats(const std::vector<estimator::Input>& samples) {
  PoseStats st;
  st.samples = samples.size();
  if (samples.empty()) return st;
  const auto n = static_cast<double>(samples.size());
  for (const estimator::Input& in : samples) {
    for (std::size_t s = 0; s < 2; ++s) {
      const estimator::SensorInput& si = in.sensor[s];
      if (!si.ok) ++st.not_ok;
      if (si.saturated) ++st.saturated;
      for (std::size_t a = 0; a < 3; ++a) {
        st.accel[s][a].mean += si.accel_mps2[a] / n;
        st.gyro[s][a].mean += si.gyro_rad_s[a] / n;
      }
    }
  }
  for (const estimator::Input& in : samples) {
    for (std::size_t s = 0; s < 2; ++s) {
      for (std::size_t a = 0; a < 3; ++a) {
        AxisStats& acc = st.accel[s][a];
        AxisStats& gyr = st.gyro[s][a];
        const double da = in.sensor[s].accel_mps2[a] - acc.mean;
        const double dg = in.sensor[s].gyro_rad_s[a] - gyr.mean;
        acc.variance += da * da;
        gyr.variance += dg * dg;
        acc.max_abs = std::max(acc.max_abs, std::fabs(in.sensor[s].accel_mps2[a]));
        gyr.max_abs = std::max(gyr.max_abs, std::fabs(in.sensor[s].gyro_rad_s[a]));
      }
    }
  }
  const double dof = std::max(1.0, n - 1.0);  // sample variance
  for (auto* triads : {&st.accel, &st.gyro}) {
    for (auto& triad : *triads) {
      for (AxisStats& axis : triad) {
        axis.variance /= dof;
        axis.stddev = std::sqrt(axis.variance);
      }
    }
  }
  return st;
}

void require_usable(const std::string& source, const PoseStats& st) {
  if (st.not_ok > 0) {
    throw std::invalid_argument(fmt::format("{}: {} sample(s) with a failed transfer; record the pose again",
                                            source, st.not_ok));
  }
  if (st.saturated > 0) {
    for (std::size_t s = 0; s < 2; ++s) {
      for (std::size_t a = 0; a < 3; ++a) {
        if (st.accel[s][a].max_abs >= lsm9ds0::kSaturationRaw * lsm9ds0::kAccelMps2PerLsb ||
            st.gyro[s][a].max_abs >= lsm9ds0::kSaturationRaw * lsm9ds0::kGyroRadSPerLsb) {
          throw std::invalid_argument(fmt::format(
              "{}: sensor{} {} axis {} saturated (|raw| >= {}): a clipped axis cannot be calibrated", source, s + 1,
              st.accel[s][a].max_abs >= lsm9ds0::kSaturationRaw * lsm9ds0::kAccelMps2PerLsb ? "accel" : "gyro",
              "xyz"[a], lsm9ds0::kSaturationRaw));
        }
      }
    }
    throw std::invalid_argument(fmt::format("{}: {} saturated sample(s)", source, st.saturated));
  }
}

}  // namespace cubed::offline
