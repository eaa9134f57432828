#!/usr/bin/env bash
# A tool whose --config defaults to a file under /etc/cubed, run without --config where that
# file does not exist: exit 2 (a usage error), nothing on stdout, and on stderr the path and
# what to do ("pass --config"). Skipped for a default that exists: the tool would then run.
# Usage: default_config.sh DEFAULT PROGRAM [ARGS...]
set -u
default=$1
program=$2
shift 2
name=$(basename "$program")
if [[ -e $default ]]; then
  echo "skip: $default exists on this machine"
  exit 0
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
"$program" "$@" >out 2>err
rc=$?
failures=0
fail() { echo "FAIL: $name $*" >&2; failures=$((failures + 1)); }
[[ $rc -eq 2 ]] || fail "without --config: exit $rc, expected 2; stderr: $(cat err)"
[[ ! -s out ]] || fail "wrote to stdout: $(cat out)"
grep -qF "$default: no such file" err || fail "stderr does not name $default: $(cat err)"
grep -qF -- "pass --config" err || fail "stderr does not say to pass --config: $(cat err)"
[[ $failures -eq 0 ]] && echo "ok: $name $*: $(head -1 err)"
exit $((failures > 0))
