#include "sim/face_pose.hpp"

#include <stdexcept>
#include <string>
#include <utility>

namespace cubed::sim {
namespace {

class FacePose final : public Scenario {
 public:
  FacePose(std::string name, double up_z) : name_(std::move(name)), up_z_(up_z) {}
  PlantState initial_state() const noexcept override { return {0.0, 0.0, 0.0}; }
  ScenarioCommand command(double, const PlantState&, const PlantInputs&) noexcept override {
    ScenarioCommand c;
    c.inputs.motor_enabled = false;
    c.inputs.held = true;  // lying still: no φ̇, no φ̈, the gyros at rest
    c.inputs.held_phi = 0.0;
    return c;
  }
  const std::string& name() const noexcept override { return name_; }
  std::optional<std::array<double, 3>> cube_frame_up() const noexcept override {
    return std::array<double, 3>{0.0, 0.0, up_z_};
  }

 private:
  std::string name_;
  double up_z_;  // +1 lying z up, −1 z down
};

}  // namespace

std::unique_ptr<Scenario> make_face_pose(std::string_view spec, std::string_view arg, bool has_arg) {
  if (has_arg && arg == "z-up") return std::make_unique<FacePose>(std::string(spec), 1.0);
  if (has_arg && arg == "z-down") return std::make_unique<FacePose>(std::string(spec), -1.0);
  throw std::invalid_argument("scenario '" + std::string(spec) +
                              "': expected face:z-up or face:z-down (the cube lying on a large face)");
}

}  // namespace cubed::sim
