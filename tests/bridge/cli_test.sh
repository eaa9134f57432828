#!/bin/sh
# cli_test.sh CUBE_BRIDGE BRIDGE_TOML: the command line as an operator meets it: --help says
# how to open it in Foxglove and states the per-client bounds, --version is the project's, usage
# and configuration errors exit 2, --check-config accepts the shipped file.
set -u
bin=$1 toml=$2
fail() { echo "FAIL: $*"; exit 1; }
help=$("$bin" --help) || fail "--help exited $?"
for text in "Open connection -> Foxglove WebSocket -> ws://cube:8765" "127.0.0.1:8765" "0.0.0.0:8765" \
            "/cube/state" "/cube/jitter" "/cube/controller" "/cube/status" "Exit status"; do
  echo "$help" | grep -qF -- "$text" || fail "--help does not say '$text'"
done
# The per-client bounds and the writer rule are policies: --help states them.
for text in "at most 32 subscriptions per client and 32 ids per request" "requests of at most 64 KiB" \
            "40 at once" "and 20 per second" "quoting at most 40 bytes" "more than 64 replies or 64 KiB" \
            "at most 1 MiB of them" "A monitor never shows a dead writer as live" \
            "a client can only subscribe and unsubscribe"; do
  echo "$help" | tr '\n' ' ' | tr -s ' ' | grep -qF -- "$text" || fail "--help does not say '$text'"
done
"$bin" --version | grep -qx "cube-bridge [0-9]*\.[0-9]*\.[0-9]*" || fail "--version: $("$bin" --version)"
"$bin" --no-such-option >/dev/null 2>&1; [ $? -eq 2 ] || fail "an unknown option does not exit 2"
"$bin" --config /nonexistent.toml >/dev/null 2>&1; [ $? -eq 2 ] || fail "a missing config does not exit 2"
"$bin" --config "$toml" --listen cube:8765 >/dev/null 2>&1; [ $? -eq 2 ] || fail "a bad --listen does not exit 2"
"$bin" --check-config "$toml" | grep -q ": ok$" || fail "--check-config refuses the shipped $toml"
echo "cube-bridge command line: ok"
