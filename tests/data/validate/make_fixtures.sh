#!/bin/sh
# Regenerates the closed-loop fixtures of tests/validate (README.md beside this
# file): runs `cleggtune simulate` on the committed truth studies and converts
# the run logs into MCAP recordings with the independent npm writer.
# Usage: cd tests/data/validate && ./make_fixtures.sh [path/to/cleggtune]
# (node >= 18 and npm; never at build or test time)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
cleggtune=${1:-$here/../../../build/cleggtune}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$here"
for name in inside outside; do
  "$cleggtune" simulate "truth_$name.yaml" --out "$tmp/$name" > "$tmp/$name.txt"
done
[ -d node_modules ] || npm ci --no-audit --no-fund
node make_validate.mjs "inside=$tmp/inside/SMC_Clegg.csv" "outside=$tmp/outside/SMC_Clegg.csv"
