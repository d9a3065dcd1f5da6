# bash completion for rodperc: the commands from `rodperc --help`, each command's options from
# `rodperc COMMAND --help` (so a new option completes without touching this file), files
# elsewhere. Installed to share/bash-completion/completions/rodperc.
_rodperc() {
  local cur=${COMP_WORDS[COMP_CWORD]} cmd=${COMP_WORDS[1]:-}
  if [ "$COMP_CWORD" -eq 1 ]; then
    local cmds
    cmds=$("${COMP_WORDS[0]}" --help 2>/dev/null | sed -n '/^commands:/,/^$/p' | awk 'NR > 1 && NF {print $1}')
    COMPREPLY=($(compgen -W "$cmds --help --version" -- "$cur"))
    return
  fi
  if [[ $cur == -* ]]; then
    local opts
    opts=$("${COMP_WORDS[0]}" "$cmd" --help 2>/dev/null | grep -oE '^  --[A-Za-z0-9-]+' | tr -d ' ')
    COMPREPLY=($(compgen -W "$opts --help" -- "$cur"))
    return
  fi
  COMPREPLY=($(compgen -f -- "$cur"))
}
complete -o filenames -F _rodperc rodperc
