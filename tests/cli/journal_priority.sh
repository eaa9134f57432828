#!/usr/bin/env bash
# A start-up failure of cubed carries the journal's "err" priority when stderr is the journal
# stream systemd announced ($JOURNAL_STREAM = DEVICE:INODE of stderr), so `journalctl -p err`
# shows it; on any other stderr the line is plain.
# Usage: journal_priority.sh CUBED
set -u
cubed=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
printf 'x = \n' >"$tmp/bad.toml"

: >"$tmp/journal"
JOURNAL_STREAM=$(stat -c '%d:%i' "$tmp/journal") "$cubed" --config "$tmp/bad.toml" 2>>"$tmp/journal"
[[ $? -eq 2 ]] || fail "bad config: exit status not 2"
line=$(head -1 "$tmp/journal")
[[ $line == "<3>cubed: $tmp/bad.toml:1:"* ]] || fail "journal stream: '$line', expected '<3>cubed: FILE:1:...'"

"$cubed" --config "$tmp/bad.toml" 2>"$tmp/plain"
line=$(head -1 "$tmp/plain")
[[ $line == "cubed: $tmp/bad.toml:1:"* ]] || fail "plain stderr: '$line'"

JOURNAL_STREAM=1:1 "$cubed" --config "$tmp/bad.toml" 2>"$tmp/other"
[[ $(head -1 "$tmp/other") != "<"* ]] || fail "a JOURNAL_STREAM naming another file must not prefix"
[[ $failures -eq 0 ]] && echo "ok: journal stream gets '<3>', other stderr plain"
exit $((failures > 0))
