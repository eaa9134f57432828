// Priorities for what a tool writes on stderr. Under systemd, stderr goes to the journal at
// priority "info" unless a line starts with "<N>" (sd-daemon(3), SyslogLevelPrefix= in
// systemd.exec(5)); with the prefix `journalctl -p err` shows a start-up failure. The prefix is
// added only when stderr is the journal stream that systemd announced in $JOURNAL_STREAM
// ("DEVICE:INODE" of the stream, systemd.exec(5)), so a terminal or a pipe sees plain lines.
#pragma once

#include <string>

namespace cubed::cli {

enum class Priority : int { err = 3, warning = 4, notice = 5, info = 6 };

// "<3>" etc. when stderr is the journal, "" otherwise (checked once per process).
const std::string& journal_prefix(Priority priority);

}  // namespace cubed::cli
