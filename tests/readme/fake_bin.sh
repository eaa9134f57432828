#!/usr/bin/env bash
# The commands the README's sh blocks run, as readme_commands_test.sh puts them on PATH (one
# symlink per name to this file; the name says what to be). Two kinds:
#   - the project's tools (cubed, cubestat, cubecal, ...): the real binary from the build tree,
#     every argument passed on, only bounded for a test: /etc/cubed/ and /usr/share/cubed/ point
#     into the scratch root, the private segment is named where the README relies on the
#     default, recordings are cut short, tools that run until stopped are stopped after a few
#     seconds. `cubecal record` first puts the simulated cube into the pose it names.
#   - what exists only on a cube (sudo, systemctl, journalctl, apt, usermod) and make: fakes
#     that check their arguments against what the project ships (units in systemd/, packages
#     in packaging/, users and groups in the sysusers files) and fail otherwise.
# Environment (exported by readme_commands_test.sh): RT_SRC, RT_ROOT, RT_STATE, RT_SEG,
# RT_ORIG_PATH, RT_TOOL_<name> (the binary of each tool, - for _).
set -u
me=$(basename "$0")
log() { echo "$(date +%T.%2N) [$me] $*" >>"$RT_STATE/calls.log"; }
die() { echo "$me (README test fake): $*" >&2; log "FAILED: $*"; exit "${2:-1}"; }
log "$*"

tool_path() {  # tool name -> binary
  local var="RT_TOOL_${1//-/_}"
  [[ -n ${!var:-} ]] || die "no binary for $1"
  echo "${!var}"
}

# /etc/cubed/... and /usr/share/cubed/... into the scratch root, in every argument (also --opt=PATH).
rewrite_args() {
  args=()
  local a
  for a in "$@"; do
    a=${a//\/etc\/cubed\//$RT_ROOT/etc/cubed/}
    a=${a//\/usr\/share\/cubed\//$RT_ROOT/usr/share/cubed/}
    args+=("$a")
  done
}
has() { local x; for x in "${args[@]}"; do [[ $x == "$1" || $x == "$1="* ]] && return 0; done; return 1; }
value_of() {  # value of option $1 in args (--opt V or --opt=V)
  local i
  for ((i = 0; i < ${#args[@]}; i++)); do
    [[ ${args[i]} == "$1" ]] && { echo "${args[i + 1]:-}"; return 0; }
    [[ ${args[i]} == "$1="* ]] && { echo "${args[i]#*=}"; return 0; }
  done
  return 1
}
set_value() {  # replace option $1's value with $2 (it is present)
  local i
  for ((i = 0; i < ${#args[@]}; i++)); do
    [[ ${args[i]} == "$1" ]] && { args[i + 1]=$2; return; }
    [[ ${args[i]} == "$1="* ]] && { args[i]="$1=$2"; return; }
  done
}
min() { awk -v a="$1" -v b="$2" 'BEGIN { print (a + 0 < b + 0) ? a : b }'; }

# Run "$@" in the background, send SIGINT after $1 s (Ctrl-C), return its own exit status.
run_then_interrupt() {
  local secs=$1; shift
  "$@" &
  local pid=$! t=0
  while kill -0 "$pid" 2>/dev/null && [[ $t -lt $((secs * 10)) ]]; do sleep 0.1; t=$((t + 1)); done
  kill -INT "$pid" 2>/dev/null
  wait "$pid"
}

# --- the simulated service, as the fake systemctl and cubecal's "hands" start it
unit_file() { echo "$RT_SRC/systemd/$1.service.in"; }
unit_name() {  # cubed, cubed.service -> cubed, if systemd/ ships it
  local u=${1%.service}
  [[ -f $(unit_file "$u") ]] || die "Unit $1 not found (systemd/ ships no $u.service)" 5
  echo "$u"
}
# A unit's process runs unless it is gone or a zombie (its parent, a fake, has exited: whoever
# inherited it may be slow to reap it).
alive() { local st; st=$(cut -d ' ' -f 3 "/proc/$1/stat" 2>/dev/null) && [[ $st != Z ]]; }
unit_pid() { [[ -f $RT_STATE/$1.pid ]] && alive "$(cat "$RT_STATE/$1.pid")" && cat "$RT_STATE/$1.pid"; }
# The unit's Exec line with this build's binaries and the scratch /etc/cubed.
unit_exec() {  # unit key (ExecStart, ExecStartPre)
  sed -e "s|@CUBED_CONFDIR@|$RT_ROOT/etc/cubed|g" -e 's|@CUBED_BINDIR@/||g' "$(unit_file "$1")" |
    sed -n "s/^$2=[-@:+!]*//p" | head -n 1
}
exec_line() {  # the Exec line's program from the build tree, its arguments as they are
  local line program
  line=$(unit_exec "$1" "$2")
  [[ -n $line ]] || return 0
  program=${line%% *}
  echo "$(tool_path "$program") ${line#* }"
}
wait_healthy() {  # the service publishes valid samples (at most 10 s); lying on a large face
  local i cubestat  # the cube has no angle φ, so no sample is valid: it publishes
  cubestat=$(tool_path cubestat)
  for i in $(seq 200); do
    if [[ ${1:-} == face:* ]]; then
      "$cubestat" --shm "$RT_SEG" --once --json 2>/dev/null | grep -q '"liveness":"running"' && return 0
    else
      "$cubestat" --shm "$RT_SEG" --once >/dev/null 2>&1 && return 0
    fi
    [[ -n $(unit_pid cubed) ]] || break
    sleep 0.05
  done
  tail -n 20 "$RT_STATE/cubed.log" >&2
  die "cubed did not publish valid samples"
}
config_scenario() { sed -n 's/^scenario = "\(.*\)"/\1/p' "$RT_ROOT/etc/cubed/cubed.toml"; }
# Start a unit as systemd would: ExecStartPre, then ExecStart in the background, then wait for it.
# cubed may be given a scenario (the simulated cube's pose) with a config of its own.
start_unit() {  # unit [scenario]: with a scenario, the simulated cube put into a pose (no ExecStartPre)
  local u=$1 scenario=${2:-} pre="" start
  [[ -z $(unit_pid "$u") ]] || return 0
  [[ -n $scenario ]] || pre=$(exec_line "$u" ExecStartPre)
  if [[ -n $pre ]]; then
    # shellcheck disable=SC2086
    $pre >>"$RT_STATE/$u.log" 2>&1 || { tail -n 5 "$RT_STATE/$u.log" >&2; die "$u: ExecStartPre failed: $pre"; }
  fi
  start=$(exec_line "$u" ExecStart)
  [[ $scenario == "$(config_scenario)" ]] && scenario=""
  if [[ $u == cubed && -n $scenario ]]; then
    sed "s|^scenario = .*|scenario = \"$scenario\"|" "$RT_ROOT/etc/cubed/cubed.toml" >"$RT_STATE/pose.toml"
    start=${start/$RT_ROOT\/etc\/cubed\/cubed.toml/$RT_STATE/pose.toml}
  fi
  # RuntimeDirectory=: where the unit's writer keeps its lock files.
  mkdir -p -m 0700 "$RT_STATE/runtime/$u"
  # shellcheck disable=SC2086
  RUNTIME_DIRECTORY=$RT_STATE/runtime/$u setsid $start >>"$RT_STATE/$u.log" 2>&1 </dev/null &
  echo $! >"$RT_STATE/$u.pid"
  echo "${scenario:-$(config_scenario)}" >"$RT_STATE/$u.scenario"
  case $u in
    cubed) wait_healthy "$scenario" ;;
    cube-balancer) sleep 0.5; touch "$RT_STATE/moving" ;;
    cube-bridge)
      local i
      for i in $(seq 50); do grep -q "serving ws://" "$RT_STATE/$u.log" && break; sleep 0.1; done
      grep -q "serving ws://" "$RT_STATE/$u.log" || { tail -n 5 "$RT_STATE/$u.log" >&2; die "cube-bridge did not start"; } ;;
  esac
  [[ -n $(unit_pid "$u") ]] || { tail -n 10 "$RT_STATE/$u.log" >&2; die "$u exited at start"; }
}
stop_unit() {
  local pid
  pid=$(unit_pid "$1") || return 0
  kill -TERM "$pid" 2>/dev/null
  for _ in $(seq 100); do alive "$pid" || break; sleep 0.05; done
  rm -f "$RT_STATE/$1.pid"
  [[ $1 == cube-balancer ]] && rm -f "$RT_STATE/moving"
  # BindsTo=cubed.service / PartOf=cubed.service
  if [[ $1 == cubed ]]; then stop_unit cube-balancer; stop_unit cube-bridge; fi
  return 0
}
# The operator puts the cube into a pose: the simulated cube is restarted in that scenario.
place_cube() {  # scenario
  [[ -n $(unit_pid cubed) ]] || die "cubed is not running (systemctl start cubed first)"
  [[ $(cat "$RT_STATE/cubed.scenario" 2>/dev/null) == "$1" ]] && return 0
  stop_unit cubed
  start_unit cubed "$1"
}
need_root() { [[ ${RT_SUDO:-0} == 1 ]] || die "$1 needs root: run it with sudo" 4; }

# --- the fakes
case $me in
sudo)
  while [[ $# -gt 0 ]]; do
    case $1 in
      -u) grep -Eq "^u $2 " "$RT_SRC"/systemd/*.sysusers.conf || [[ $2 == root ]] ||
            die "-u $2: no such user (the sysusers files in systemd/ create: $(awk '$1 == "u" { printf "%s ", $2 }' "$RT_SRC"/systemd/*.sysusers.conf))"
          shift 2 ;;
      -E|-H) shift ;;
      --) shift; break ;;
      -*) die "option $1 not faked" ;;
      *) break ;;
    esac
  done
  [[ $# -gt 0 ]] || die "no command"
  RT_SUDO=1 exec "$@" ;;

systemctl)
  signal="" now=0 verb=""
  units=()
  while [[ $# -gt 0 ]]; do
    case $1 in
      -s|--signal) signal=$2; shift 2 ;;
      --signal=*) signal=${1#*=}; shift ;;
      --now) now=1; shift ;;
      -*) die "option $1 not faked" ;;
      *) if [[ -z $verb ]]; then verb=$1; else units+=("$(unit_name "$1")") || exit 5; fi; shift ;;
    esac
  done
  case $verb in
    start|restart|enable|stop|disable|kill|status|is-active) [[ ${#units[@]} -gt 0 ]] || die "$verb: no unit" ;;
    daemon-reload) need_root "systemctl $verb"; exit 0 ;;
    *) die "verb '$verb' not faked" ;;
  esac
  [[ $verb == status || $verb == is-active ]] || need_root "systemctl $verb"
  rc=0
  for u in "${units[@]}"; do
    case $verb in
      start) start_unit "$u" ;;
      restart) stop_unit "$u"; start_unit "$u" ;;
      enable) touch "$RT_STATE/$u.enabled"; [[ $now == 1 ]] && start_unit "$u" ;;
      disable) rm -f "$RT_STATE/$u.enabled"; [[ $now == 1 ]] && stop_unit "$u" ;;
      stop) stop_unit "$u" ;;
      kill) pid=$(unit_pid "$u") || die "$u is not running"
            kill -s "${signal:-TERM}" "$pid" || die "kill -s $signal failed" ;;
      status|is-active)
        if pid=$(unit_pid "$u"); then
          echo "● $u.service - $(sed -n 's/^Description=//p' "$(unit_file "$u")")"
          echo "     Active: active (running); Main PID: $pid ($u)"
        else
          echo "● $u.service"; echo "     Active: inactive (dead)"; rc=3
        fi ;;
    esac
  done
  exit $rc ;;

journalctl)
  units=()
  while [[ $# -gt 0 ]]; do
    case $1 in
      -u|--unit) units+=("$(unit_name "$2")") || exit 1; shift 2 ;;
      --unit=*) units+=("$(unit_name "${1#*=}")") || exit 1; shift ;;
      -n|--lines) shift 2 ;;
      -b|-e|-f|--no-pager|-x) shift ;;
      *) die "argument $1 not faked" ;;
    esac
  done
  [[ ${#units[@]} -gt 0 ]] || die "no -u UNIT"
  for u in "${units[@]}"; do cat "$RT_STATE/$u.log" 2>/dev/null; done
  exit 0 ;;

apt|apt-get)
  [[ ${1:-} == install || ${1:-} == remove || ${1:-} == purge ]] || die "verb '${1:-}' not faked"
  need_root "$me $1"
  shift
  shipped=$(sed -n 's/^set(CPACK_DEBIAN_[A-Z]*_PACKAGE_NAME \([a-z0-9-]*\))/\1/p' "$RT_SRC/packaging/cpack.cmake")
  [[ $# -gt 0 ]] || die "no package"
  for p in "$@"; do
    [[ $p == -y ]] && continue
    name=${p#./}; name=${name%%_*}
    grep -qx "$name" <<<"$shipped" || die "$p: not a package the project builds ($(echo $shipped))" 100
    if [[ $p == ./* ]]; then
      # NAME_VERSION-1~debNN_ARCH.deb (packaging/cpack.cmake), the version or the release a glob.
      [[ $p =~ ^\./[a-z0-9-]+_(\*|[0-9.]+-1)~deb(12|13)_(amd64|arm64)\.deb$ ]] ||
        die "$p: not a NAME_VERSION-1~deb12|13_ARCH.deb that make packages writes" 100
    fi
    echo "apt (README test fake): $p: ok"
  done
  exit 0 ;;

usermod)
  need_root usermod
  groups="" user=""
  while [[ $# -gt 0 ]]; do
    case $1 in
      -aG) groups=$2; shift 2 ;;
      -a) shift ;;
      -G) groups=$2; shift 2 ;;
      -*) die "option $1 not faked" ;;
      *) user=$1; shift ;;
    esac
  done
  [[ -n $user ]] || die "no user (is \$USER set?)"
  for g in ${groups//,/ }; do
    grep -Eq "^g $g " "$RT_SRC"/systemd/*.sysusers.conf || die "group $g: the project creates no such group"
  done
  exit 0 ;;

tee)
  # Writing into /etc/cubed (a drop-in) needs root, as on the cube; the path is the scratch root's.
  rewrite_args "$@"
  for a in "$@"; do [[ $a == /etc/* ]] && need_root "tee $a"; done
  exec /usr/bin/tee "${args[@]}" ;;

make)
  # Check that the targets exist, without recursing: make -n in the source tree.
  out=$(env PATH="$RT_ORIG_PATH" make -n -C "$RT_SRC" "$@" 2>&1) || { echo "$out" | tail -n 5 >&2; die "make -n $*: failed"; }
  echo "make (README test fake): make -n $* ok"
  exit 0 ;;

# --- the project's tools
cubed)
  rewrite_args "$@"
  if has --check-config || has --help || has --version; then exec "$(tool_path cubed)" "${args[@]}"; fi
  has --shm || args+=(--shm "$RT_SEG.direct")
  has --cycles || args+=(--cycles 400)
  exec "$(tool_path cubed)" "${args[@]}" ;;

cubestat)
  rewrite_args "$@"
  has --shm || has --config || args+=(--shm "$RT_SEG")
  bin=$(tool_path cubestat)
  if has --record; then
    d=$(value_of --duration || echo 60)
    set_value --duration "$(min "$d" 60)" 2>/dev/null || true
    # Beside a running `cube-balancer --identify` the recording lasts as long as the balancer's
    # bounded run; otherwise 2 s.
    "$bin" "${args[@]}" &
    pid=$!
    t=0
    while kill -0 "$pid" 2>/dev/null; do
      if [[ ! -e $RT_STATE/identifying && $t -ge 15 ]] || [[ -e $RT_STATE/identify-done ]]; then
        kill -INT "$pid" 2>/dev/null; rm -f "$RT_STATE/identify-done"; break
      fi
      sleep 0.1; t=$((t + 1))
    done
    wait "$pid"
    exit $?
  fi
  # Positionals (interval, count): interval mode runs until Ctrl-C without a count.
  positionals=0
  for ((i = 0; i < ${#args[@]}; i++)); do
    case ${args[i]} in
      --shm|--config|--writer|--duration|--samples|--poll|--window|--record) i=$((i + 1)) ;;
      -*) ;;
      *) positionals=$((positionals + 1)) ;;
    esac
  done
  rc=0
  if has --watch; then
    run_then_interrupt 1 "$bin" "${args[@]}" || rc=$?
  elif has --once || has --hist || has --help || has --version; then
    "$bin" "${args[@]}" || rc=$?
  else
    [[ $positionals -eq 0 ]] && args+=(0.3)
    [[ $positionals -le 1 ]] && args+=(3)
    run_then_interrupt 20 "$bin" "${args[@]}" || rc=$?
  fi
  # While the controller jumps the cube up, a sample may be invalid for a few cycles: the
  # verdict 1 is then a fact about the cube, not about the command.
  [[ $rc -eq 1 && -e $RT_STATE/moving ]] && { log "exit 1 while the cube moves: accepted"; rc=0; }
  exit $rc ;;

cubecal)
  rewrite_args "$@"
  bin=$(tool_path cubecal)
  if [[ ${args[0]:-} == record ]] && ! has --help; then
    if has --face; then place_cube "face:$(value_of --face)"
    elif has --moving; then place_cube rock
    elif has --angle-deg; then place_cube "static:$(value_of --angle-deg)"
    elif has --angle; then place_cube "static:$(value_of --angle)"
    fi
    has --shm || args+=(--shm "$RT_SEG")
    if has --samples; then set_value --samples "$(min "$(value_of --samples)" 200)"; else args+=(--samples 100); fi
  fi
  # A fit without --config means the default /etc/cubed/cubed.toml, here the scratch root's;
  # without --out the tool itself writes the drop-in beside it.
  if [[ ${args[0]:-} == fit ]] && ! has --help; then
    has --config || args+=(--config "$RT_ROOT/etc/cubed/cubed.toml")
  fi
  exec "$bin" "${args[@]}" ;;

cubeid)
  rewrite_args "$@"
  if [[ ${args[0]:-} == fit ]] && ! has --help; then
    has --config || args+=(--config "$RT_ROOT/etc/cubed/cubed.toml")
  fi
  exec "$(tool_path cubeid)" "${args[@]}" ;;

cube-balancer)
  rewrite_args "$@"
  bin=$(tool_path cube-balancer)
  if has --check-config || has --help || has --version || has --safe-off; then exec "$bin" "${args[@]}"; fi
  # The README runs it by hand for the identification: on a face, then bounded in cycles.
  place_cube "$(config_scenario)"
  has --shm || args+=(--shm "$RT_SEG")
  has --cycles || args+=(--cycles "${RT_IDENTIFY_CYCLES:-2000}")
  touch "$RT_STATE/moving"
  has --identify && touch "$RT_STATE/identifying"
  rc=0
  "$bin" "${args[@]}" 2>>"$RT_STATE/balancer-by-hand.log" || rc=$?
  rm -f "$RT_STATE/moving"
  has --identify && { touch "$RT_STATE/identify-done"; rm -f "$RT_STATE/identifying"; }
  [[ $rc -eq 0 ]] || tail -n 20 "$RT_STATE/balancer-by-hand.log" >&2
  exit $rc ;;

cube-bridge)
  rewrite_args "$@"
  bin=$(tool_path cube-bridge)
  if has --check-config || has --help || has --version; then exec "$bin" "${args[@]}"; fi
  has --shm || args+=(--shm "$RT_SEG")
  has --listen || args+=(--listen 127.0.0.1:0)
  run_then_interrupt 2 "$bin" "${args[@]}"
  exit $? ;;

cube-balancer-lqr|cube-sim|cube-replay)
  rewrite_args "$@"
  # --write puts the gains beside the default /etc/cubed/balancer.toml: the scratch root's.
  if [[ $me == cube-balancer-lqr ]] && has --write && ! has --balancer-config; then
    args+=(--balancer-config "$RT_ROOT/etc/cubed/balancer.toml")
  fi
  exec "$(tool_path "$me")" "${args[@]}" ;;

*) die "not a faked command" ;;
esac
