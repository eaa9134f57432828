// Which segment cubestat shows: --config's [shm] name, and the cubed segments it lists when the
// one it looks for does not exist.
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fixed_segment.hpp"
#include "subprocess.hpp"

namespace cubed::cubestat::test {
namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

struct TempConfig {
  std::string path;
  explicit TempConfig(const std::string& text)
      : path(std::filesystem::temp_directory_path() / ("cubestat_cfg_" + std::to_string(::getpid()) + ".toml")) {
    std::ofstream(path) << text;
  }
  ~TempConfig() { std::remove(path.c_str()); }
};

TEST(CubestatDiscovery, ConfigNamesTheSegment) {
  const FixedSegment seg("by_config");
  const TempConfig cfg("[shm]\nname = \"" + seg.name + "\"\n");
  const Output o = run({"--config", cfg.path, "--once"});
  EXPECT_EQ(o.exit_status, 0) << o.err;
  EXPECT_TRUE(contains(o.out, " V12     ok ")) << o.out;
}

TEST(CubestatDiscovery, ConfigErrorsNameTheFileAndKey) {
  const Output missing = run({"--config", "/nonexistent/cubed.toml", "--once"});
  EXPECT_EQ(missing.exit_status, 2);
  EXPECT_TRUE(contains(missing.err, "/nonexistent/cubed.toml: no such file")) << missing.err;

  const TempConfig wrong_type("[shm]\nname = 5\n");
  const Output type = run({"--config", wrong_type.path, "--once"});
  EXPECT_EQ(type.exit_status, 2);
  EXPECT_TRUE(contains(type.err, wrong_type.path + ": shm.name: expected a string")) << type.err;

  const TempConfig broken("[shm\n");
  const Output syntax = run({"--config", broken.path, "--once"});
  EXPECT_EQ(syntax.exit_status, 2);
  EXPECT_TRUE(contains(syntax.err, broken.path + ":1:")) << syntax.err;

  const Output both = run({"--config", broken.path, "--shm", "/x", "--once"});
  EXPECT_EQ(both.exit_status, 2) << "--config and --shm exclude each other";
}

// The service runs under another name than the one asked for: cubestat names the segments
// that exist, and how to show one.
TEST(CubestatDiscovery, AMissingSegmentListsTheOnesThatExist) {
  const FixedSegment seg("listed");
  const Output o = run({"--shm", unique_name("absent"), "--once"});
  EXPECT_EQ(o.exit_status, 2);
  EXPECT_TRUE(contains(o.err, "does not exist")) << o.err;
  EXPECT_TRUE(contains(o.err, "a cubed segment exists: " + seg.name)) << o.err;
  EXPECT_TRUE(contains(o.err, "cubestat --shm " + seg.name)) << o.err;
}

// Writers killed with -9 leave their segments behind, more than cubestat lists: the one whose
// writer lives is listed still, ahead of them, though their names sort first.
TEST(CubestatDiscovery, ALiveWriterIsListedAheadOfDeadOnes) {
  std::vector<std::string> dead;
  for (int i = 0; i < 10; ++i) {
    dead.push_back(unique_name("a.dead." + std::to_string(i)));
    const pid_t child = ::fork();
    if (child == 0) {
      // A writer that dies without unlinking its segment, as kill -9 leaves it.
      shm::SegmentWriter w = FixedSegment::create(dead.back(), kHour);
      w.set_running();
      ::_exit(0);
    }
    ASSERT_GT(child, 0);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the dying writer failed";
  }
  const FixedSegment live("z.live");
  const Output o = run({"--shm", unique_name("absent"), "--once"});
  for (const std::string& name : dead) {  // what the dead writers could not remove themselves
    ::shm_unlink(name.c_str());
    std::remove((shm::default_lock_dir() + name + ".lock").c_str());
  }
  EXPECT_EQ(o.exit_status, 2);
  EXPECT_TRUE(contains(o.err, "a cubed segment exists: " + live.name + " (writer running")) << o.err;
  EXPECT_TRUE(contains(o.err, "left by writers that are dead")) << o.err;
  EXPECT_TRUE(contains(o.err, "(writer gone (its process is dead)")) << o.err;
  EXPECT_LT(o.err.find(live.name), o.err.find(dead.front() + " ")) << "the live writer is not listed first:\n" << o.err;
}

}  // namespace
}  // namespace cubed::cubestat::test
