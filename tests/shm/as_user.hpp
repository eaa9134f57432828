#pragma once
// Running a piece of a test as another user: a forked child switches to an unused numeric uid
// (and a gid of the caller's choosing) and reports what it saw through its exit status. The
// kernel needs no passwd entry for that, so no account is created; it needs root.
#include <grp.h>
#include <pwd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <functional>

namespace cubed::shm::test {

// `count` consecutive ids that no user and no group has; 0 if none in 62100..63000.
inline uid_t unused_ids(unsigned count) {
  for (uid_t id = 62100; id < 63000; id += count) {
    bool free = true;
    for (uid_t k = id; k < id + count; ++k) free = free && getpwuid(k) == nullptr && getgrgid(k) == nullptr;
    if (free) return id;
  }
  return 0;
}

// Runs `body` in a child as uid `uid`, gid and only group `gid`; returns its exit status (body's
// return value), or -1 if the child could not switch or died.
inline int run_as(uid_t uid, gid_t gid, const std::function<int()>& body) {
  const pid_t child = fork();
  if (child < 0) return -1;
  if (child == 0) {
    if (setgroups(1, &gid) != 0 || setgid(gid) != 0 || setuid(uid) != 0) _exit(126);
    _exit(body());
  }
  int status = 0;
  if (waitpid(child, &status, 0) != child || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status) == 126 ? -1 : WEXITSTATUS(status);
}

}  // namespace cubed::shm::test
