#!/usr/bin/env bash
# Fails on an include against the layering in docs/architecture.md: a header in
# include/cacc/ROOM/ may include headers of ROOM itself and of the rooms its row of the rooms
# table names in its last column ("may include"), and so may the room's umbrella header
# include/cacc/ROOM.hpp; anything else is reported, one line each.
#   bash scripts/check-layering.sh [source-dir]
set -euo pipefail
src=${1:-$(dirname "$0")/..}
doc=$src/docs/architecture.md
[ -f "$doc" ] || { echo "check-layering: $doc: no such file" >&2; exit 2; }
declare -A allowed
rooms=" $(cd "$src/include/cacc" && ls -d */ | tr -d / | tr '\n' ' ') "
while IFS= read -r row; do
  room=$(sed -E 's/^\| `([a-z_]+)\/` \|.*/\1/' <<<"$row")
  allowed[$room]=" $room "
  for w in $(awk -F'|' '{print $(NF-1)}' <<<"$row" | tr -c 'a-z_\n' ' '); do
    [[ "$rooms" == *" $w "* ]] && allowed[$room]+="$w "
  done
done < <(grep -E '^\| `[a-z_]+/` \|' "$doc")
[ ${#allowed[@]} -gt 0 ] || { echo "check-layering: no rooms table in $doc" >&2; exit 2; }
bad=0
for dir in "$src"/include/cacc/*/; do
  room=$(basename "$dir")
  if [ -z "${allowed[$room]:-}" ]; then
    echo "include/cacc/$room/: a room docs/architecture.md does not list"; bad=1; continue
  fi
  while IFS= read -r hit; do
    file=${hit%%:*}
    to=$(sed -E 's/.*#include "cacc\/([a-z_]+)[\/.].*/\1/' <<<"$hit")
    if [[ "${allowed[$room]}" != *" $to "* ]]; then
      echo "${file#"$src"/}: includes cacc/$to/, which $room/ may not (it may include:${allowed[$room]% })"
      bad=1
    fi
  done < <(grep -rHE '^#include "cacc/[a-z_]+[/.]' "$dir" || true)
done
# A room's umbrella header (include/cacc/ROOM.hpp) follows the room's row too.
for umbrella in "$src"/include/cacc/*.hpp; do
  room=$(basename "$umbrella" .hpp)
  [ -n "${allowed[$room]:-}" ] || continue
  while IFS= read -r hit; do
    to=$(sed -E 's/.*#include "cacc\/([a-z_]+)[\/.].*/\1/' <<<"$hit")
    if [[ "${allowed[$room]}" != *" $to "* ]]; then
      echo "include/cacc/$room.hpp: includes cacc/$to/, which $room/ may not (it may include:${allowed[$room]% })"
      bad=1
    fi
  done < <(grep -hE '^#include "cacc/[a-z_]+[/.]' "$umbrella" || true)
done
# The generators are programs on the library alone: nothing of apps/ (apps/common included).
while IFS= read -r hit; do
  echo "${hit#"$src"/}: a generator includes apps/ (its flags are cacc/cli/)"
  bad=1
done < <(grep -rHnE '^#include "(common|\.\./apps)/' "$src"/generators || true)
# Thin apps (docs/architecture.md, "Apps"): no program's own file over 300 lines, apps/common/
# only the programs' shared flags and messages, apps/compiled/ only instantiation units.
for f in "$src"/apps/*.cpp; do
  n=$(wc -l <"$f")
  [ "$n" -le 300 ] || { echo "${f#"$src"/}: $n lines; an app is at most 300 (its logic goes into include/cacc/)"; bad=1; }
done
common_ok=" default_model.hpp flags.hpp json_report.cpp json_report.hpp log_options.hpp loop_messages.hpp prediction_report.hpp staging.hpp train_main.cpp train_main.hpp tune_report.hpp "
for f in "$src"/apps/common/*; do
  [[ "$common_ok" == *" $(basename "$f") "* ]] ||
    { echo "${f#"$src"/}: apps/common/ holds the programs' flags and messages only (docs/architecture.md)"; bad=1; }
done
for f in "$src"/apps/compiled/*; do
  code=$(grep -vE '^\s*(//|#include|$)' "$f" | wc -l)
  [ "$code" -le 2 ] ||
    { echo "${f#"$src"/}: $code lines of code; apps/compiled/ holds instantiations only"; bad=1; }
done
[ $bad = 0 ] && echo "layering: every include of include/cacc/ follows docs/architecture.md; the apps are thin"
exit $bad
