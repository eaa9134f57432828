// The accelerometer z axes from the cube lying still on its two large faces. Poses about the
// pivot turn gravity in the x–y plane only, so they leave each chip's z offset inseparable from
// the print tilt Θ (at rest f_z = g·sin Θ: 20 mg of offset reads as about 1° on one chip).
// Lying on a large face, the rotation axis z of the cube frame is vertical and every chip reads
// the cube-frame specific force (0, 0, +g) lying z up and (0, 0, −g) turned over, z down.
// Per sensor the two z means chip_up, chip_down (datasheet SI, chip axis) then give
//   f_z = k·chip + c,  k = 2g / (chip_up − chip_down),  c = g − k·chip_up
// i.e. sign = sign(k), scale = |k|, offset = c, as for x and y (pose_fit.hpp). The sign comes
// from the data; pose_fit checks it against the x, y signs (a mounting is a rotation).
// Offline only (allocates, throws).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "estimator/types.hpp"
#include "offline/pose_stats.hpp"

namespace cubed::offline {

enum class Face { z_up, z_down };

// "z-up" / "z-down", as --face takes them.
const char* face_name(Face face) noexcept;
std::optional<Face> face_from_name(std::string_view name) noexcept;

struct FaceRecording {
  Face face = Face::z_up;
  std::string source;                     // the file, for messages
  std::vector<estimator::Input> samples;  // read_raw_samples()
};

// Lying on a large face: |z| of each chip at least this, |x| and |y| at most this (in g, at the
// datasheet sensitivity; the sign of z is the mounting's, so only its size is judged). A few %
// of gain error and tens of mg of offset are far inside; a cube standing on its edge or
// propped at an angle is far outside.
inline constexpr double kFaceMinZ_g = 0.8;
inline constexpr double kFaceMaxXY_g = 0.2;

// Why mean accelerations (datasheet SI, chip axes, [sensor][x, y, z]) are not those of a cube
// lying on a large face, naming the sensor and the axis; nothing if they are. For cubecal record
// (its first second) and fit (the whole recording).
std::optional<std::string> off_face_reason(const std::array<std::array<double, 3>, 2>& accel_mean_mps2,
                                           double g_mps2);

struct FaceZFit {
  double chip_up = 0, chip_down = 0;  // mean chip z lying z up / z down, m/s² (datasheet)
  double k = 0, c = 0;                // f_z = k·chip + c
};

struct FaceFit {
  std::string up_source, down_source;
  PoseStats up, down;
  std::array<FaceZFit, 2> sensor;  // per sensor
};

// Refuses (std::invalid_argument naming the file) unless exactly one z-up and one z-down
// recording are given, both usable (require_usable), both lying on a face (off_face_reason),
// and each chip's z reads with opposite signs on the two (else the cube lay on one face twice).
FaceFit fit_faces(const std::vector<FaceRecording>& faces, double g_mps2);

}  // namespace cubed::offline
