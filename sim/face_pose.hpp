// The cube lying still on one of its two large faces, the poses that calibrate the
// accelerometer z axes (docs/calibration.md): the rotation axis z of the cube frame is then
// vertical, so every chip reads the cube-frame specific force (0, 0, +g) lying z up
// ("face:z-up") and (0, 0, −g) turned over ("face:z-down"), plus its own errors; the gyros read
// the rest rate (zero plus their offsets). The plant is held at φ = 0 with the motor off, so
// the truth log says φ = 0 and the plant's Θ, which is what the calibration is to find.
#pragma once

#include <memory>
#include <string_view>

#include "sim/scenario.hpp"

namespace cubed::sim {

// spec: the whole scenario text (for messages); arg: what follows "face:", has_arg: whether
// there was a ':'. Throws std::invalid_argument naming the spec and the two faces.
std::unique_ptr<Scenario> make_face_pose(std::string_view spec, std::string_view arg, bool has_arg);

}  // namespace cubed::sim
