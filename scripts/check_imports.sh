#!/usr/bin/env bash
# Checks that every import points down the flow of data (ARCHITECTURE.md): a module may name
# `crate::X` only for an X at or before its own place in LAYERS. Prints the module graph it
# found (who imports whom) and every upward import; exits 1 if there is one.
#
#   scripts/check_imports.sh          # from the repository root; CI runs it
set -euo pipefail
cd "$(dirname "$0")/.."

LAYERS=(rng motion curve synth search library eval cli app)

rank() {
  local i
  for i in "${!LAYERS[@]}"; do
    if [ "${LAYERS[$i]}" = "$1" ]; then echo "$i"; return; fi
  done
  echo -1
}

bad=0
declare -A edges
for file in $(find src -name '*.rs' ! -path src/main.rs ! -path src/lib.rs | sort); do
  rel=${file#src/}
  module=${rel%%/*}
  module=${module%.rs}
  own=$(rank "$module")
  if [ "$own" -lt 0 ]; then
    echo "$file: module '$module' is not in LAYERS (scripts/check_imports.sh)"
    bad=1
    continue
  fi
  # Every `crate::X` path, in `use` lines and inline, outside line comments.
  while IFS=: read -r line target; do
    [ -z "$target" ] && continue
    t=$(rank "$target")
    edges["$module -> $target"]=1
    if [ "$t" -lt 0 ]; then
      echo "$file:$line: crate::$target is not in LAYERS"
      bad=1
    elif [ "$t" -gt "$own" ]; then
      echo "$file:$line: '$module' imports crate::$target, which is above it in the flow"
      bad=1
    fi
  done < <(sed -e 's://.*$::' "$file" | grep -no 'crate::[a-z_]*' | sed 's/crate:://' || true)
done

echo "module graph (importer -> imported):"
for e in "${!edges[@]}"; do
  case "$e" in
    "rng -> rng"|"motion -> motion"|"curve -> curve"|"synth -> synth"|"search -> search"|"library -> library"|"eval -> eval"|"cli -> cli"|"app -> app") ;;
    *) echo "  $e" ;;
  esac
done | sort

if [ "$bad" != 0 ]; then
  echo "upward imports found: the flow is ${LAYERS[*]}"
  exit 1
fi
echo "imports follow the flow: ${LAYERS[*]}"
