#!/usr/bin/env bash
# Pastes the output of `daectl list --markdown` between the markers of docs/scenarios.md (the
# ctest harness.docs_keys checks that they agree). Usage: scripts/update-scenario-docs.sh [DAECTL]
# (default build/src/daectl).
set -euo pipefail
daectl="$(realpath "${1:-$(dirname "$0")/../build/src/daectl}")"
cd "$(dirname "$0")/.."
doc=docs/scenarios.md
listing="$("$daectl" list --markdown; echo x)"  # the x keeps trailing newlines
listing="${listing%x}"
begin='<!-- daectl list --markdown: begin -->'
end='<!-- daectl list --markdown: end -->'
grep -qF "$begin" "$doc" && grep -qF "$end" "$doc" || { echo "$doc: markers missing" >&2; exit 1; }
tmp="$(mktemp)"
{
  sed "/^$begin\$/q" "$doc"
  printf '%s' "$listing"
  sed -n "/^$end\$/,\$p" "$doc"
} >"$tmp"
mv "$tmp" "$doc"
echo "updated $doc from $daectl list --markdown"
