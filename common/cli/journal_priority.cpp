#include "cli/journal_priority.hpp"

#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>

namespace cubed::cli {
namespace {

bool stderr_is_journal() {
  const char* stream = std::getenv("JOURNAL_STREAM");
  if (stream == nullptr) return false;
  unsigned long long device = 0, inode = 0;
  if (std::sscanf(stream, "%llu:%llu", &device, &inode) != 2) return false;
  struct stat st {};
  if (fstat(2, &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == device && static_cast<unsigned long long>(st.st_ino) == inode;
}

}  // namespace

const std::string& journal_prefix(Priority priority) {
  static const bool journal = stderr_is_journal();
  static const std::string none;
  static const std::string prefixes[] = {"<0>", "<1>", "<2>", "<3>", "<4>", "<5>", "<6>", "<7>"};
  return journal ? prefixes[static_cast<int>(priority)] : none;
}

}  // namespace cubed::cli
