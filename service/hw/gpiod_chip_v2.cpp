// gpiod_chip.hpp on libgpiod 2's C API (Raspberry Pi OS trixie: 2.2; bookworm-backports: 2.1).
// libgpiod 2 opens chips by path only and has no chip iterator: names and numbers map to
// /dev/<name> and /dev/gpiochipN as its tools do (tools/tools-common.c, chip_path_lookup), and
// a label is found by opening every chip gpiochip_device_paths() lists.
#include <cerrno>
#include <string>

#include "hw/gpiod_chip.hpp"
#include "hw/gpiod_v2.hpp"

namespace cubed::hw {
namespace {

gpiod_chip* open_by_label(const std::string& label) {
  for (const std::string& path : gpiochip_device_paths()) {
    GpiodChip chip(gpiod_chip_open(path.c_str()));
    if (!chip) continue;  // not readable by this user: as 1.6's gpiod_chip_open_by_label, look on
    const std::optional<GpioChipInfo> info = gpio_chip_info(chip.get());
    if (info && info->label == label) return chip.release();
  }
  errno = ENOENT;  // 1.6 says the same for a label no chip has
  return nullptr;
}

struct LineConfigFree {
  void operator()(gpiod_line_config* config) const noexcept { gpiod_line_config_free(config); }
};
struct RequestConfigFree {
  void operator()(gpiod_request_config* config) const noexcept { gpiod_request_config_free(config); }
};
struct ChipInfoFree {
  void operator()(gpiod_chip_info* info) const noexcept { gpiod_chip_info_free(info); }
};

}  // namespace

gpiod_chip* open_gpiod_chip(const GpioChipSpec& spec) {
  switch (spec.by) {
    case GpioChipSpec::By::path: return gpiod_chip_open(spec.text.c_str());
    case GpioChipSpec::By::name: return gpiod_chip_open(("/dev/" + spec.text).c_str());
    case GpioChipSpec::By::number:  // "07" is chip 7, as 1.6's gpiod_chip_open_by_number reads it
      return gpiod_chip_open(("/dev/gpiochip" + std::to_string(std::stoul(spec.text))).c_str());
    case GpioChipSpec::By::label: return open_by_label(spec.text);
  }
  return nullptr;
}

void GpiodChipCloser::operator()(gpiod_chip* chip) const noexcept { gpiod_chip_close(chip); }

// An ioctl (GPIO_GET_CHIPINFO_IOCTL) and an allocation on every call, unlike 1.6.
std::optional<GpioChipInfo> gpio_chip_info(gpiod_chip* chip) {
  const std::unique_ptr<gpiod_chip_info, ChipInfoFree> info(gpiod_chip_get_info(chip));
  if (!info) return std::nullopt;
  return GpioChipInfo{gpiod_chip_info_get_name(info.get()), gpiod_chip_info_get_label(info.get()),
                      static_cast<unsigned>(gpiod_chip_info_get_num_lines(info.get()))};
}

// A chip this user cannot open is left out (1.6's iterator gave up on the whole list instead).
std::vector<GpioChipInfo> list_gpio_chips() {
  std::vector<GpioChipInfo> chips;
  for (const std::string& path : gpiochip_device_paths()) {
    const GpiodChip chip(gpiod_chip_open(path.c_str()));
    if (!chip) continue;
    if (std::optional<GpioChipInfo> info = gpio_chip_info(chip.get())) chips.push_back(std::move(*info));
  }
  return chips;
}

const char* gpiod_library_version() noexcept { return gpiod_api_version(); }

gpiod_line_request* request_gpiod_line(gpiod_chip* chip, unsigned offset, const std::string& consumer,
                                       gpiod_line_settings* settings) {
  std::unique_ptr<gpiod_line_config, LineConfigFree> line_config(gpiod_line_config_new());
  std::unique_ptr<gpiod_request_config, RequestConfigFree> request_config(gpiod_request_config_new());
  if (!line_config || !request_config) return nullptr;  // ENOMEM
  if (gpiod_line_config_add_line_settings(line_config.get(), &offset, 1, settings) != 0) return nullptr;
  gpiod_request_config_set_consumer(request_config.get(), consumer.c_str());
  gpiod_line_request* request = gpiod_chip_request_lines(chip, request_config.get(), line_config.get());
  const int err = errno;  // the request's, past the frees
  line_config.reset();
  request_config.reset();
  errno = err;
  return request;
}

}  // namespace cubed::hw
