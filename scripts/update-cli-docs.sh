#!/usr/bin/env bash
# Regenerates the option tables of docs/cli.md from the binary (`aviary options --markdown`);
# the test Cli.DocsHoldTheCurrentOptionTables fails until this is run after an option change.
# Usage: scripts/update-cli-docs.sh [BUILD_DIR]
set -euo pipefail
build=${1:-build}
doc=docs/cli.md
marker='The tables below are the output of `aviary options --markdown`; a test checks they match.'
line=$(grep -nF "$marker" "$doc" | cut -d: -f1)
[[ -n "$line" ]] || { echo "update-cli-docs: marker line not found in $doc" >&2; exit 1; }
tmp=$(mktemp)
head -n "$line" "$doc" > "$tmp"
echo >> "$tmp"
"$build/src/aviary/cli/aviary" options --markdown >> "$tmp"
mv "$tmp" "$doc"
