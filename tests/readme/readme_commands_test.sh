#!/usr/bin/env bash
# Every command in the README is run.
#
# The rule: every ```sh block of README.md is a bash script, and every line of it a command
# that must succeed. The blocks run in order, each as `bash -e -o pipefail`, in one scratch
# directory (files one block writes, the next reads: the calibration's recordings), with
# fake_bin.sh's commands first on PATH:
#   - the project's tools are the real binaries of this build, given every option the README
#     gives; for a test they are only bounded: /etc/cubed/ and /usr/share/cubed/ are a scratch
#     root whose cubed.toml is config/sim.toml (the simulated cube) on a private segment, the
#     tools that would use the default segment are given that one, recordings are cut short,
#     and what runs until Ctrl-C gets a Ctrl-C after a few seconds. `cubecal record` first puts
#     the simulated cube into the pose it names, as the operator would;
#   - sudo, systemctl, journalctl, apt, usermod are fakes that accept only what the project
#     ships (units in systemd/, packages in packaging/, users and groups in the sysusers files),
#     and systemctl runs each unit's ExecStartPre= and ExecStart= from this build; make is
#     checked with `make -n` (no recursion into make demo / make test).
# A ```cpp block whose first line is `// NAME.cpp` is written to NAME.cpp first (the README's
# controller example, which its sh block compiles against a scratch install of cubed-dev's
# files); the test then runs the compiled program against the simulated service for a second.
# So a misspelt tool or option fails here: the shell's 127, CLI11's exit 2.
# Before the README, a self-check: a block with a misspelt option must fail.
#
# Usage: readme_commands_test.sh SOURCE_DIR BUILD_DIR WORK_DIR TOOL=BINARY...
set -u
src=$1 build=$2 work=$3
shift 3
here=$(cd "$(dirname "$0")" && pwd)
start_s=$(date +%s.%N)

rm -rf "$work"
mkdir -p "$work"/{bin,state,run,root/etc/cubed/cubed.toml.d,root/usr/share/cubed,prefix}
work=$(cd "$work" && pwd)
export RT_SRC=$src RT_ROOT=$work/root RT_STATE=$work/state RT_ORIG_PATH=$PATH
export RT_SEG=/cubed.readme.$$
export USER=${USER:-$(id -un)}
# The writers' lock files outside a unit (shm/README.md, "The lock directory"): in the work dir.
mkdir -p -m 0700 "$work/xdg"
export XDG_RUNTIME_DIR=$work/xdg
for pair in "$@"; do
  name=${pair%%=*}
  export "RT_TOOL_${name//-/_}=${pair#*=}"
  ln -s "$here/fake_bin.sh" "$work/bin/$name"
done
for name in sudo systemctl journalctl apt apt-get usermod make tee; do ln -s "$here/fake_bin.sh" "$work/bin/$name"; done

cleanup() {
  local f pid
  for f in "$RT_STATE"/*.pid; do
    [[ -e $f ]] || continue
    pid=$(cat "$f")
    kill -TERM "$pid" 2>/dev/null
  done
  sleep 0.3
  for f in "$RT_STATE"/*.pid; do [[ -e $f ]] && kill -KILL "$(cat "$f")" 2>/dev/null; done
  rm -f /dev/shm/"${RT_SEG#/}"*
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }

# --- the scratch root: what the package installs in /etc/cubed and /usr/share/cubed, for the
#     simulated cube on a private segment.
sed -e "s|^name = \"/cubed.sim\"|name = \"$RT_SEG\"|" "$src/config/sim.toml" >"$RT_ROOT/etc/cubed/cubed.toml"
grep -q "^name = \"$RT_SEG\"" "$RT_ROOT/etc/cubed/cubed.toml" || fail "config/sim.toml: no [shm] name line to point at $RT_SEG"
sed -e "s|^state = \"/cubed.sim\"|state = \"$RT_SEG\"|" "$src/config/balancer.toml" >"$RT_ROOT/etc/cubed/balancer.toml"
grep -q "^state = \"$RT_SEG\"" "$RT_ROOT/etc/cubed/balancer.toml" || fail "config/balancer.toml: no [channels] state line"
sed -e "s|^state = \"/cubed.state\"|state = \"$RT_SEG\"|" -e 's|^listen = .*|listen = "127.0.0.1:0"|' \
  "$src/config/bridge.toml" >"$RT_ROOT/etc/cubed/bridge.toml"
cp "$src/config/sim.toml" "$RT_ROOT/usr/share/cubed/sim.toml"

# cubed-dev's files (headers, library, cubed-shm.pc) in a scratch prefix, for pkg-config.
cmake --install "$build" --component shm --prefix "$work/prefix" >"$work/install-shm.log" 2>&1 ||
  { cat "$work/install-shm.log"; fail "cmake --install --component shm"; }
pc=$(find "$work/prefix" -name cubed-shm.pc | head -n 1)
[[ -n $pc ]] || fail "the shm component installs no cubed-shm.pc"
export PKG_CONFIG_PATH=$(dirname "$pc")

export PATH="$work/bin:$PATH"

# --- the blocks
extract_sh() {  # README -> one file per ```sh block in DIR, named 01.sh, 02.sh, ...
  awk -v dir="$2" '
    /^[ \t]*```sh[ \t]*$/ { n++; inblock = 1; file = sprintf("%s/%02d.sh", dir, n); printf "" > file; next }
    inblock && /^[ \t]*```[ \t]*$/ { inblock = 0; close(file); next }
    inblock { sub(/^   /, ""); print >> file }
  ' "$1"
}
extract_sources() {  # ```cpp blocks whose first line is // NAME.cpp -> NAME.cpp in DIR
  awk -v dir="$2" '
    /^```cpp[ \t]*$/ { inblock = 1; first = 1; file = ""; next }
    inblock && /^```[ \t]*$/ { inblock = 0; if (file != "") close(file); next }
    inblock && first { first = 0; if (match($0, /^\/\/ [A-Za-z0-9_.-]+\.cpp$/)) { file = dir "/" substr($0, 4); printf "" > file } }
    inblock && file != "" { print >> file }
  ' "$1"
}
run_blocks() {  # DIR_OF_BLOCKS RUN_DIR [retry]: each block in order; stops at the first failure
  local block n=0 rc
  for block in "$1"/*.sh; do
    [[ -e $block ]] || continue
    n=$((n + 1))
    echo "--- block $(basename "$block" .sh):"
    sed 's/^/    /' "$block"
    (cd "$2" && BASH_XTRACEFD=9 timeout 120 bash -e -o pipefail -x "$block" 9>"$block.trace") >"$block.out" 2>&1
    rc=$?
    if [[ $rc -ne 0 && ${3:-} == retry ]]; then
      # The closed loop on a loaded machine can fault (a late sample in the jump-up), as on a
      # cube: once more. A wrong tool or option fails the same way again.
      echo "    failed (exit $rc: $(grep -v '^\s*$' "$block.out" | tail -n 1 | cut -c1-160)), once more"
      (cd "$2" && BASH_XTRACEFD=9 timeout 120 bash -e -o pipefail -x "$block" 9>"$block.trace") >"$block.out" 2>&1
      rc=$?
    fi
    if [[ $rc -ne 0 ]]; then
      echo "    FAILED (exit $rc); its output:"
      tail -n 30 "$block.out" | sed 's/^/    | /'
      echo "    the commands it ran:"
      sed 's/^/    | /' "$block.trace"
      echo "    the fakes' calls:"
      tail -n 10 "$RT_STATE/calls.log" 2>/dev/null | sed 's/^/    | /'
      return 1
    fi
    echo "    ok ($(grep -c '^+ ' "$block.trace") commands)"
  done
  [[ $n -gt 0 ]] || { echo "no sh blocks"; return 1; }
}

# --- self-check: a misspelt option, an unshipped unit and a missing sudo must each fail
n=0
for bad in 'cubestat --oncee' 'sudo systemctl start cubedd' 'systemctl start cubed' \
           'sudo apt install ./cubd_1.0-1_arm64.deb' 'sudo apt install ./cubed_1.0-1_arm64.deb' 'cubecal fit --pose=0:x.csv --out x.toml --configg x'; do
  n=$((n + 1))
  (
    d=$work/self/$n
    mkdir -p "$d/blocks"
    printf '```sh\n%s\n```\n' "$bad" >"$d/README.md"
    extract_sh "$d/README.md" "$d/blocks"
    if run_blocks "$d/blocks" "$d" >"$d/out" 2>&1; then
      cat "$d/out"; echo "FAIL: self-check: '$bad' passed"; exit 1
    fi
  ) &
done
for ((i = 0; i < n; i++)); do wait -n || fail "self-check"; done
echo "self-check: a misspelt option, an unknown unit, a missing sudo, an unshipped package fail"

# --- the README
mkdir -p "$work/blocks"
extract_sh "$src/README.md" "$work/blocks"
extract_sources "$src/README.md" "$work/run"
echo "README.md: $(ls "$work/blocks"/*.sh | wc -l) sh blocks, $(cat "$work/blocks"/*.sh | grep -cv '^\s*\(#.*\)\?$') command lines;" \
     "sources: $(cd "$work/run" && ls *.cpp 2>/dev/null | tr '\n' ' ')"
run_blocks "$work/blocks" "$work/run" retry || fail "a README command failed (above)"

# What the blocks left behind is what the README says they make.
for f in pose_-45.csv face_z-up.csv motion.csv cal.svg ident.csv run.csv my_controller; do
  [[ -s $work/run/$f ]] || fail "the README's commands did not make $f"
done
for f in 50-calibration.toml 60-model.toml 70-mode.toml; do
  [[ -s $RT_ROOT/etc/cubed/cubed.toml.d/$f ]] || fail "no /etc/cubed/cubed.toml.d/$f"
done
# The controller example reads the simulated service's samples.
timeout -s INT 1 "$work/run/my_controller" "$RT_SEG" >"$work/my_controller.out" 2>&1
grep -q '^phi ' "$work/my_controller.out" || { cat "$work/my_controller.out"; fail "my_controller printed no sample"; }
echo "my_controller: $(grep -c '^phi ' "$work/my_controller.out") valid samples in 1 s"

echo "ok: every command of README.md ran ($(grep -c . "$RT_STATE/calls.log") calls to the project's tools and fakes)," \
     "$(awk -v s="$start_s" -v e="$(date +%s.%N)" 'BEGIN { printf "%.1f", e - s }') s"
