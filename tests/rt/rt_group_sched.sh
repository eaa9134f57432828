#!/bin/bash
# A SCHED_FIFO refused by RT group scheduling, for real: on a kernel with CONFIG_RT_GROUP_SCHED
# a new cgroup of the cpu hierarchy has cpu.rt_runtime_us = 0 and the kernel refuses SCHED_FIFO
# inside it with EPERM, capabilities or not (what a systemd service meets on such a kernel). The
# real cubed is started in such a cgroup: its log must name RT group scheduling, the cgroup's
# file and the fix; then, with the budget the fix gives, the same cubed gets SCHED_FIFO.
# Usage: rt_group_sched.sh CUBED SIM_TOML. Exit 77 (skipped) without root or without RT groups.
set -euo pipefail
cubed=$1 config=$2

[[ $(id -u) == 0 ]] || { echo "SKIP: needs root to create a cgroup"; exit 77; }
# The cpu controller's v1 hierarchy (RT group scheduling exposes cpu.rt_runtime_us only there).
mount_point=$(awk '$0 ~ / - cgroup / { split($NF, o, ","); for (i in o) if (o[i] == "cpu") print $5 }' \
              /proc/self/mountinfo | head -1)
if [[ -z $mount_point || ! -e $mount_point/cpu.rt_runtime_us ]]; then
  echo "SKIP: this kernel has no RT group scheduling (no cpu.rt_runtime_us in a cgroup v1 cpu hierarchy)"
  exit 77
fi
# Below the hierarchy's root, which holds the whole RT bandwidth (sched_rt_runtime_us).
parent=$mount_point
dir=$parent/cubed-rt-group-test.$$
work=$(mktemp -d)
cleanup() {
  [[ -d $dir ]] && { cat "$dir/cgroup.procs" 2>/dev/null | while read -r p; do echo "$p" > "$parent/cgroup.procs"; done; rmdir "$dir"; }
  rm -rf "$work"
}
trap cleanup EXIT
mkdir "$dir"
echo "cgroup $dir: cpu.rt_runtime_us = $(cat "$dir/cpu.rt_runtime_us")"

run_in_cgroup() {  # LOG: cubed for 40 cycles inside $dir
  bash -c 'echo $$ > "$1/cgroup.procs" && shift && exec "$@"' _ "$dir" \
    "$cubed" --config "$config" --shm "/cubed.rtgroup.$$" --cycles 40 > "$1" 2>&1
}

fail=0
expect() {  # LOG TEXT
  if grep -qF -- "$2" "$1"; then echo "ok: $2"; else echo "FAIL: the log does not say: $2"; fail=1; fi
}

run_in_cgroup "$work/refused.log" || { echo "FAIL: cubed exited $? (log below)"; fail=1; }
sed 's/^/  | /' "$work/refused.log" | grep -i "SCHED_FIFO\|degraded" || true
expect "$work/refused.log" "SCHED_FIFO priority 80: Operation not permitted"
expect "$work/refused.log" "the kernel has RT group scheduling (CONFIG_RT_GROUP_SCHED)"
expect "$work/refused.log" "$dir/cpu.rt_runtime_us = 0"
expect "$work/refused.log" "systemd does not support RT group scheduling"
expect "$work/refused.log" "echo 500000 > $dir/cpu.rt_runtime_us"
expect "$work/refused.log" "running degraded"

# The fix as the log gives it (the parent is the root, which has its budget).
echo 500000 > "$dir/cpu.rt_runtime_us"
run_in_cgroup "$work/fixed.log" || { echo "FAIL: cubed exited $? with the budget"; fail=1; }
expect "$work/fixed.log" "SCHED_FIFO priority 80 ok"
if grep -q "running degraded" "$work/fixed.log"; then echo "FAIL: still degraded with a budget"; fail=1; fi
exit $fail
