#!/usr/bin/env bash
# Keeps the house as drawn (../shared/DESIGN.md, "Allowed dependencies"): fails when a module
# includes a module it must not. Usage: scripts/check_layers.sh (from anywhere; exit 1 on a
# violation, listing each offending include as file:line).
set -euo pipefail
cd "$(dirname "$0")/.."

# module: the modules it may include (itself always).
declare -A allowed=(
  [core]=""
  [io]="core"
  [fit]="core"
  [scan]="core fit"
  [mesh]="core"
  [render]="core"
  [pipeline]="core scan fit mesh"
  [cli]="core pipeline io render"
  [viewer]="core pipeline io render"
)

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
      echo "$file:$line: $module must not include $used ($text)"
      status=1
    fi
  done < <(grep -rnE '^\s*#\s*include\s+"colorsurf/[a-z_]+/' "$dir" || true)
done
if [[ $status == 0 ]]; then
  echo "layering: every include follows DESIGN.md's arrows"
fi
exit $status
