# bash completion for the cubed tools. Installed once per command under
# /usr/share/bash-completion/completions/, where bash-completion loads it on first use.
# Options and subcommands come from the program's own --help, so this file never lists them
# and never disagrees with the program.

# The long options and subcommands of PROGRAM [SUBCOMMAND], from its --help.
_cubed_help_words() {
  local help
  help=$("$@" --help 2>/dev/null) || return
  # Options: every --long-name at the start of an option line ("  -c,--config TEXT ...").
  printf '%s\n' "$help" | sed -n 's/^ *\(-[A-Za-z],\)\{0,1\}\(--[A-Za-z0-9][A-Za-z0-9-]*\).*/\2/p'
  # Subcommands: the indented words under "Subcommands:".
  printf '%s\n' "$help" | sed -n '/^Subcommands:/,/^$/s/^  \([a-z][a-z0-9-]*\) .*/\1/p'
}

_cubed_complete() {
  local cur=${COMP_WORDS[COMP_CWORD]} prev=${COMP_WORDS[COMP_CWORD-1]}
  local program=${COMP_WORDS[0]} sub="" i
  # The subcommand, if one was given before the word being completed.
  local subcommands
  subcommands=$(_cubed_help_words "$program" | grep -v '^--')
  for ((i = 1; i < COMP_CWORD; i++)); do
    if [[ -n $subcommands ]] && grep -qx -- "${COMP_WORDS[i]}" <<<"$subcommands"; then
      sub=${COMP_WORDS[i]}
      break
    fi
  done
  case $prev in
    --config|-c|--check-config|--out|--in|--truth|--record|--log|--face|--pose|--file)
      # A file (for --face and --pose, NAME:FILE takes a file after the colon too).
      COMPREPLY=($(compgen -f -- "$cur"))
      return
      ;;
  esac
  if [[ $cur == -* ]]; then
    COMPREPLY=($(compgen -W "$(_cubed_help_words "$program" ${sub:+"$sub"} | grep '^--')" -- "$cur"))
  elif [[ -z $sub && -n $subcommands ]]; then
    COMPREPLY=($(compgen -W "$subcommands" -- "$cur"))
  else
    COMPREPLY=($(compgen -f -- "$cur"))
  fi
}

complete -F _cubed_complete cubed cube-sim cube-replay cubestat cubecal cubeid cube-balancer cube-balancer-lqr cube-bridge
