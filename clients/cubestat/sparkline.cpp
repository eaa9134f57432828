#include "sparkline.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace cubed::cubestat {

Sparkline sparkline(const std::vector<double>& values) {
  static constexpr std::array<const char*, 8> kBlocks = {"\u2581", "\u2582", "\u2583", "\u2584",
                                                         "\u2585", "\u2586", "\u2587", "\u2588"};
  Sparkline out;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : values)
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (!(lo <= hi)) {  // no finite value at all
    out.text.assign(values.size(), ' ');
    return out;
  }
  out.lo = lo;
  out.hi = hi;
  const double span = hi - lo;
  for (double v : values) {
    if (!std::isfinite(v)) {
      out.text.push_back(' ');
      continue;
    }
    int level = span > 0.0 ? static_cast<int>((v - lo) / span * 7.0 + 0.5) : 3;  // flat: middle
    out.text += kBlocks[static_cast<std::size_t>(std::clamp(level, 0, 7))];
  }
  return out;
}

Sparkline phi_sparkline(const shm::Segment& segment, uint64_t newest_seq, uint64_t span_samples, int columns) {
  if (columns < 1) columns = 1;
  const auto n_cols = static_cast<std::size_t>(columns);
  std::vector<double> sum(n_cols, 0.0);
  std::vector<uint64_t> count(n_cols, 0);
  span_samples = std::min<uint64_t>({span_samples, newest_seq, shm::kRingCapacity - 1});
  uint64_t used = 0;
  if (span_samples > 0) {
    const uint64_t first = newest_seq - span_samples + 1;
    for (uint64_t seq = first; seq <= newest_seq; ++seq) {
      shm::RingSample s{};
      if (segment.ring[seq % shm::kRingCapacity].load(s) != shm::ReadResult::ok || s.state.sample_seq != seq) continue;
      const std::size_t col = static_cast<std::size_t>((seq - first) * n_cols / span_samples);
      sum[col] += s.state.phi;
      ++count[col];
      ++used;
    }
  }
  std::vector<double> mean(n_cols, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < n_cols; ++i)
    if (count[i] > 0) mean[i] = sum[i] / static_cast<double>(count[i]);
  Sparkline out = sparkline(mean);
  out.samples = used;
  return out;
}

}  // namespace cubed::cubestat
