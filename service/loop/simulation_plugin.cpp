#include "loop/simulation_plugin.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace cubed::service {
namespace {

// Where to look, from the executable's own path (never from the environment: cubed holds
// capabilities, and a library path from its caller would run the caller's code with them).
std::vector<std::filesystem::path> candidates() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const std::filesystem::path dir = exe.parent_path();
  return {dir / kSimulationPluginFile, (dir / CUBED_SIM_PLUGIN_RELATIVE_DIR / kSimulationPluginFile).lexically_normal()};
}

const SimulationPlugin* open_plugin(const std::filesystem::path& path, std::string& tried) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    tried += "\n  " + path.string() + ": not there";
    return nullptr;
  }
  // RTLD_NOW: an unresolved symbol fails here, at start-up, not in the loop.
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = ::dlerror();
    tried += "\n  " + path.string() + ": " + (why ? why : "dlopen failed");
    return nullptr;
  }
  using Entry = const SimulationPlugin* (*)();
  const auto entry = reinterpret_cast<Entry>(::dlsym(handle, kSimulationPluginSymbol));
  const SimulationPlugin* plugin = entry ? entry() : nullptr;
  if (plugin == nullptr)
    throw std::runtime_error(path.string() + " has no " + kSimulationPluginSymbol + "(): not the simulated-hardware plug-in");
  if (plugin->abi != kSimulationPluginAbi)
    throw std::runtime_error(path.string() + " is plug-in ABI " + std::to_string(plugin->abi) + ", expected " +
                             std::to_string(kSimulationPluginAbi) + " (from another build of cubed?)");
  return plugin;
}

std::mutex g_mutex;
const SimulationPlugin* g_plugin = nullptr;  // loaded once, never unloaded

[[noreturn]] void not_found(const std::string& tried) {
  throw std::runtime_error(std::string("bus.kind = \"fake\" needs the simulated-hardware plug-in ") +
                           kSimulationPluginFile + " (the package's, or the build tree's beside cubed); tried:" +
                           tried);
}

}  // namespace

const SimulationPlugin& simulation_plugin() {
  const std::lock_guard lock(g_mutex);
  if (g_plugin == nullptr) {
    std::string tried;
    for (const std::filesystem::path& path : candidates())
      if ((g_plugin = open_plugin(path, tried)) != nullptr) break;
    if (g_plugin == nullptr) not_found(tried);
  }
  return *g_plugin;
}

void load_simulation_plugin(const std::filesystem::path& file) {
  const std::lock_guard lock(g_mutex);
  std::string tried;
  const SimulationPlugin* plugin = open_plugin(file, tried);
  if (plugin == nullptr) not_found(tried);
  g_plugin = plugin;
}

}  // namespace cubed::service
