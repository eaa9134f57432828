// [lsm9ds0] -> lsm9ds0::Params (bus timing and self-checks; device and addresses are in [bus]).
// Keys and ranges: lsm9ds0::for_each_param (service/lsm9ds0/params.hpp).
#include "config/sections.hpp"

namespace cubed::config {

void read_lsm9ds0(TableReader& root, Config& config) {
  lsm9ds0::Params& p = config.lsm9ds0;
  TableReader t = root.table("lsm9ds0");
  lsm9ds0::for_each_param(p, [&](const char* key, uint32_t& field, int64_t lo, int64_t hi, const char* unit) {
    t.integer(key, field, lo, hi, unit);
  });
  t.finish();
}

}  // namespace cubed::config
