#!/usr/bin/env bash
# The command-line conventions of every tool (common/cli/command_line.hpp): --help and --version
# exit 0 and print on stdout only; an unknown option exits 2 and explains itself on stderr only,
# naming the option and pointing to --help.
# Usage: exit_codes.sh VERSION PROGRAM [SUBCOMMAND]
set -u
version=$1
program=$2
sub=${3:-}
name=$(basename "$program")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL: $name${sub:+ $sub} $*" >&2; failures=$((failures + 1)); }

run() {  # run ARGS...: sets rc, out, err
  "$program" ${sub:+"$sub"} "$@" >"$tmp/out" 2>"$tmp/err"
  rc=$?
  out=$(cat "$tmp/out")
  err=$(cat "$tmp/err")
}

run --bogus
[[ $rc -eq 2 ]] || fail "--bogus: exit $rc, expected 2"
[[ -z $out ]] || fail "--bogus: wrote to stdout: $out"
[[ $err == *--bogus* ]] || fail "--bogus: stderr does not name the option: $err"
[[ $err == *--help* ]] || fail "--bogus: stderr does not point to --help: $err"

run --help
[[ $rc -eq 0 ]] || fail "--help: exit $rc, expected 0"
[[ $out == *Usage:* ]] || fail "--help: no usage on stdout"
[[ -z $err ]] || fail "--help: wrote to stderr: $err"

if [[ -z $sub ]]; then
  run --version
  [[ $rc -eq 0 ]] || fail "--version: exit $rc, expected 0"
  [[ $out == "$name $version"* ]] || fail "--version: printed '$out', expected '$name $version...'"
  [[ $(wc -l <"$tmp/out") -eq 1 ]] || fail "--version: expected one line"
  [[ -z $err ]] || fail "--version: wrote to stderr: $err"
fi

[[ $failures -eq 0 ]] && echo "ok: $name${sub:+ $sub}: --bogus 2, --help 0, ${sub:+(subcommand)}${sub:---version 0 ($out)}"
exit $((failures > 0))
