#include "offline/face_fit.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace cubed::offline {
namespace {

std::array<std::array<double, 3>, 2> accel_means(const PoseStats& st) {
  std::array<std::array<double, 3>, 2> m{};
  for (std::size_t s = 0; s < 2; ++s) {
    for (std::size_t a = 0; a < 3; ++a) m[s][a] = st.accel[s][a].mean;
  }
  return m;
}

std::string list(const std::vector<const FaceRecording*>& recordings) {
  std::string out;
  for (const FaceRecording* r : recordings) out += (out.empty() ? "" : ", ") + r->source;
  return out;
}

}  // namespace

const char* face_name(Face face) noexcept { return face == Face::z_up ? "z-up" : "z-down"; }

std::optional<Face> face_from_name(std::string_view name) noexcept {
  if (name == "z-up") return Face::z_up;
  if (name == "z-down") return Face::z_down;
  return std::nullopt;
}

std::optional<std::string> off_face_reason(const std::array<std::array<double, 3>, 2>& accel_mean_mps2,
                                           double g_mps2) {
  for (std::size_t s = 0; s < 2; ++s) {
    const auto& m = accel_mean_mps2[s];
    const double x = m[0] / g_mps2, y = m[1] / g_mps2, z = m[2] / g_mps2;
    if (std::fabs(z) < kFaceMinZ_g || std::fabs(x) > kFaceMaxXY_g || std::fabs(y) > kFaceMaxXY_g) {
      return fmt::format("sensor{} accel reads x {:+.3f} g, y {:+.3f} g, z {:+.3f} g: the cube is not lying on a "
                         "large face (that needs |z| >= {} g and |x|, |y| <= {} g)",
                         s + 1, x, y, z, kFaceMinZ_g, kFaceMaxXY_g);
    }
  }
  return std::nullopt;
}

FaceFit fit_faces(const std::vector<FaceRecording>& faces, double g_mps2) {
  std::vector<const FaceRecording*> up, down;
  for (const FaceRecording& f : faces) (f.face == Face::z_up ? up : down).push_back(&f);
  const char* how = "lay the cube on a large face with z up, record it (cubecal record --face z-up), turn it over "
                    "and record again (--face z-down), and give both to fit";
  if (up.empty() || down.empty()) {
    const bool have_up = !up.empty();
    throw std::invalid_argument(fmt::format(
        "only the {} face is given ({}): the z axes need both faces, z up and z down; {}",
        have_up ? "z-up" : "z-down", list(have_up ? up : down), how));
  }
  for (const auto* group : {&up, &down}) {
    if (group->size() > 1) {
      throw std::invalid_argument(fmt::format("{} {} recordings given ({}): give exactly one of each face",
                                              group->size(), face_name(group->front()->face), list(*group)));
    }
  }
  FaceFit fit;
  fit.up_source = up.front()->source;
  fit.down_source = down.front()->source;
  fit.up = pose_stats(up.front()->samples);
  fit.down = pose_stats(down.front()->samples);
  for (const auto& [source, st] : {std::pair{&fit.up_source, &fit.up}, std::pair{&fit.down_source, &fit.down}}) {
    require_usable(*source, *st);
    if (const auto why = off_face_reason(accel_means(*st), g_mps2)) {
      throw std::invalid_argument(fmt::format("{}: {}", *source, *why));
    }
  }
  for (std::size_t s = 0; s < 2; ++s) {
    FaceZFit& z = fit.sensor[s];
    z.chip_up = fit.up.accel[s][2].mean;
    z.chip_down = fit.down.accel[s][2].mean;
    if ((z.chip_up > 0) == (z.chip_down > 0)) {
      throw std::invalid_argument(fmt::format(
          "sensor{} accel z reads {:+.3f} g in {} (z-up) and {:+.3f} g in {} (z-down), the same sign: both "
          "recordings lie on the same face; turn the cube over for the other one",
          s + 1, z.chip_up / g_mps2, fit.up_source, z.chip_down / g_mps2, fit.down_source));
    }
    z.k = 2.0 * g_mps2 / (z.chip_up - z.chip_down);
    z.c = g_mps2 - z.k * z.chip_up;
  }
  return fit;
}

}  // namespace cubed::offline
