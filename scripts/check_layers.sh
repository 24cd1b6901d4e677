#!/usr/bin/env bash
# Keeps the house as drawn (../shared/DESIGN.md, "Allowed dependencies"): fails when a module
# includes a module it must not. Usage: scripts/check_layers.sh (from anywhere; exit 1 on a
# violation, listing each offending include as file:line). Includes listed in
# scripts/layering_debt.txt ("file include", one a line) are the known debt being paid off: they
# are reported but pass; a new violation fails, and so does a listed one that is gone (so the
# list only shrinks).
set -euo pipefail
cd "$(dirname "$0")/.."

# module: the modules it may include (itself always).
declare -A allowed=(
  [core]=""
  [io]="core"
  [fit]="core"
  [scan]="core fit"
  [mesh]="core"
  [synth]="core"
  [align]="core"
  [render]="core"
  [pipeline]="core scan fit mesh synth align"
  [cli]="core pipeline io render align"
  [viewer]="core pipeline io render"
)

debt_file=scripts/layering_debt.txt
declare -A debt=()
if [[ -f $debt_file ]]; then
  while read -r file include; do
    [[ -z $file || $file == \#* ]] && continue
    debt["$file $include"]=1
  done <"$debt_file"
fi
declare -A seen=()

status=0
for module in "${!allowed[@]}"; do
  case $module in
    cli | viewer) dir=$module ;;
    *) dir=src/colorsurf/$module ;;
  esac
  [[ -d $dir ]] || continue
  ok=" $module ${allowed[$module]} "
  while IFS=: read -r file line text; do
    used=${text#*\"colorsurf/}
    used=${used%%/*}
    if [[ $ok != *" $used "* ]]; then
      include=${text#*\"}
      include=${include%%\"*}
      if [[ -n ${debt["$file $include"]:-} ]]; then
        seen["$file $include"]=1
        echo "$file:$line: known debt: $module includes $used ($include)"
      else
        echo "$file:$line: $module must not include $used ($text)"
        status=1
      fi
    fi
  done < <(grep -rnE '^\s*#\s*include\s+"colorsurf/[a-z_]+/' "$dir" || true)
done
for entry in "${!debt[@]}"; do
  if [[ -z ${seen["$entry"]:-} ]]; then
    echo "$debt_file: '$entry' is paid off: remove it from the list"
    status=1
  fi
done
if [[ $status == 0 ]]; then
  echo "layering: every include follows DESIGN.md's arrows (${#debt[@]} known debts listed)"
fi
exit $status
