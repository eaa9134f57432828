#!/usr/bin/env bash
# The bash completion (common/completion/cubed.bash) offers what the programs' --help lists:
# long options, subcommands, and a subcommand's own options after it.
# Usage: completion_test.sh SCRIPT DIR...   (DIRs hold the built programs)
set -u
script=$1
shift
for d in "$@"; do PATH=$d:$PATH; done
# shellcheck source=/dev/null
source "$script"
failures=0
expect() {  # expect WANT WORD...: completing the last WORD offers WANT
  local want=$1
  shift
  COMP_WORDS=("$@")
  COMP_CWORD=$(($# - 1))
  COMPREPLY=()
  _cubed_complete
  if printf '%s\n' "${COMPREPLY[@]}" | grep -qx -- "$want"; then
    echo "ok: '$*' offers $want"
  else
    echo "FAIL: '$*' offers '${COMPREPLY[*]}', not $want" >&2
    failures=$((failures + 1))
  fi
}
expect --watch cubestat --wa
expect --version cubed --vers
expect --check-config cubed --check
expect record cubecal rec
expect fit cubeid f
expect --face cubecal record --fa
expect --config cubeid fit --con
expect --no-write cubeid fit --no-w
expect --scenario cube-sim --scen
expect --identify cube-balancer --ident
exit $((failures > 0))
