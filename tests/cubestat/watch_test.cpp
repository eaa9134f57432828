// --watch under a pseudo-terminal: it draws frames, and on Ctrl-C or SIGTERM leaves the
// alternate screen and shows the cursor again as the very last thing it writes.
#include <signal.h>

#include <string>

#include <gtest/gtest.h>

#include "fixed_segment.hpp"
#include "subprocess.hpp"

namespace cubed::cubestat::test {
namespace {

const std::string kEnter = "\x1b[?1049h\x1b[?25l";    // alternate screen, cursor hidden
const std::string kRestore = "\x1b[?25h\x1b[?1049l";  // cursor shown, alternate screen left

void expect_restored(const Output& o) {
  EXPECT_EQ(o.exit_status, 0) << "healthy segment, normal end on the signal";
  ASSERT_GE(o.out.size(), kRestore.size());
  EXPECT_EQ(o.out.substr(0, kEnter.size()), kEnter);
  EXPECT_EQ(o.out.substr(o.out.size() - kRestore.size()), kRestore) << "ends with the restore sequence";
  EXPECT_NE(o.out.find("phi over the last"), std::string::npos);
  EXPECT_NE(o.out.find("V12........... 0x0007"), std::string::npos);
  // At 10 Hz for ~1 s: several frames, each starting at the home position.
  std::size_t frames = 0;
  for (std::size_t p = o.out.find("\x1b[H"); p != std::string::npos; p = o.out.find("\x1b[H", p + 1)) ++frames;
  EXPECT_GE(frames, 3U);
}

TEST(CubestatWatch, RestoresTheTerminalOnCtrlC) {
  const FixedSegment seg("watch_int");
  expect_restored(run_in_pty({"--shm", seg.name, "--watch"}, 1000, SIGINT));
}

TEST(CubestatWatch, RestoresTheTerminalOnSigterm) {
  const FixedSegment seg("watch_term");
  expect_restored(run_in_pty({"--shm", seg.name, "--watch"}, 1000, SIGTERM));
}

}  // namespace
}  // namespace cubed::cubestat::test
