#!/usr/bin/env bash
# cubed --check-config: "FILE: ok" on stdout and exit 0 for a good file; for a bad one exit 2,
# nothing on stdout, and the error on stderr naming the file (data on stdout, errors on stderr);
# with a drop-in, the files read are listed, and an error in the drop-in names it.
# Usage: check_config_streams.sh CUBED GOOD_CONFIG
set -u
cubed=$1 good=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }

"$cubed" --check-config "$good" >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 0 ]] || fail "good config: exit $rc: $(cat "$tmp/err")"
grep -q "$good: ok" "$tmp/out" || fail "good config: stdout '$(cat "$tmp/out")'"
[[ ! -s $tmp/err ]] || fail "good config: stderr '$(cat "$tmp/err")'"

sed 's/^period_ms = .*/period_ms = "five"/' "$good" >"$tmp/bad.toml"
"$cubed" --check-config "$tmp/bad.toml" >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 2 ]] || fail "bad config: exit $rc, expected 2"
[[ ! -s $tmp/out ]] || fail "bad config: wrote to stdout '$(cat "$tmp/out")'"
grep -q "bad.toml" "$tmp/err" || fail "bad config: stderr does not name the file: '$(cat "$tmp/err")'"
grep -q "period_ms" "$tmp/err" || fail "bad config: stderr does not name the key: '$(cat "$tmp/err")'"
# A drop-in: listed on stdout when good; when bad, the error names the drop-in, not the main file.
cp "$good" "$tmp/main.toml"
mkdir "$tmp/main.toml.d"
printf '[service]\npriority = 70\n' >"$tmp/main.toml.d/50-test.toml"
"$cubed" --check-config "$tmp/main.toml" >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 0 ]] || fail "good drop-in: exit $rc: $(cat "$tmp/err")"
grep -qx "  read $tmp/main.toml.d/50-test.toml" "$tmp/out" || fail "good drop-in: not listed: '$(cat "$tmp/out")'"
printf '[service]\npriority = 700\n' >"$tmp/main.toml.d/50-test.toml"
"$cubed" --check-config "$tmp/main.toml" >"$tmp/out" 2>"$tmp/err"
rc=$?
[[ $rc -eq 2 ]] || fail "bad drop-in: exit $rc, expected 2"
grep -q "^$tmp/main.toml.d/50-test.toml:2:1: service.priority = 700" "$tmp/err" ||
  fail "bad drop-in: stderr does not name the drop-in and line: '$(cat "$tmp/err")'"
[[ $failures -eq 0 ]] && echo "ok: --check-config: $(cat "$tmp/err")"
exit $((failures > 0))
