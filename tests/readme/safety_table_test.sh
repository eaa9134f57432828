#!/usr/bin/env bash
# docs/safety.md's hazard table against the suite: every row names at least one test, every
# test it names is registered with ctest, and every GoogleTest case it names (Suite.Case,
# after its ctest name in the same cell) is one that ctest's binary really runs. A row whose
# test was renamed, removed or never written fails here.
#
# Usage: safety_table_test.sh SOURCE_DIR BUILD_DIR
set -u
src=$1 build=$2
doc=$src/docs/safety.md
fail=0
bad() { echo "FAIL: docs/safety.md row $1: $2"; fail=1; }

[ -r "$doc" ] || { echo "FAIL: cannot read $doc"; exit 1; }
registered=$(ctest --test-dir "$build" -N | sed -n 's/^ *Test *#[0-9]*: *\([^ ]*\).*/\1/p')
declare -A cases_of  # ctest name -> the binary's Suite.Case lines

# The binary ctest runs for a test (cubed_add_gtest: the command is the target's file, named
# as the test).
cases() {
  local name=$1 cmd
  if [ -z "${cases_of[$name]+set}" ]; then
    # -V lists the commands of the fixtures it needs too: the test's own is its target's file.
    cmd=$(ctest --test-dir "$build" -N -V -R "^${name}\$" | sed -n 's/.*Test command: *\([^ ]*\).*/\1/p' |
      awk -v n="$name" '{k = split($0, p, "/")} p[k] == n {print; exit}')
    if [ -n "$cmd" ] && [ -x "$cmd" ]; then
      cases_of[$name]=$("$cmd" --gtest_list_tests 2>/dev/null |
        awk '/^[^ ]/ {suite=$1; next} /^  / {print suite $1}')
    else
      cases_of[$name]=""
    fi
  fi
  printf '%s\n' "${cases_of[$name]}"
}

rows=0
while IFS= read -r line; do
  id=$(printf '%s' "$line" | awk -F'|' '{gsub(/ /, "", $2); print $2}')
  case $id in [A-Z][0-9]*) ;; *) continue ;; esac
  rows=$((rows + 1))
  cell=$(printf '%s' "$line" | awk -F'|' '{print $(NF-1)}')
  tests=0 current=""
  for token in $(printf '%s' "$cell" | grep -o '`[^`]*`' | tr -d '`'); do
    if printf '%s' "$token" | grep -Eq '^[a-z0-9_]+_test$'; then
      tests=$((tests + 1)) current=$token
      printf '%s\n' "$registered" | grep -qx "$token" || bad "$id" "test $token is not registered with ctest"
    elif printf '%s' "$token" | grep -Eq '^[A-Za-z0-9_]+\.[A-Za-z0-9_]+$'; then
      if [ -z "$current" ]; then
        bad "$id" "case $token names no ctest test before it"
      elif ! cases "$current" | grep -qx "$token"; then
        bad "$id" "$current does not run $token"
      fi
    fi
  done
  [ "$tests" -gt 0 ] || bad "$id" "names no test (its last column: '$cell')"
done <"$doc"

[ "$rows" -ge 10 ] || bad "-" "only $rows rows found: is the table's format still '| ID | ... | test |'?"
[ "$fail" -eq 0 ] && echo "docs/safety.md: $rows rows, every one with a registered test that runs"
exit "$fail"
