#!/usr/bin/env bash
# Instructions per GAPS decision (valgrind --tool=callgrind), masked and
# unmasked, at 9 and 100 modules: the difference between a long and a short
# run divided by the decisions between them, so that start-up costs cancel.
#
#   scripts/callgrind.sh BINARY [more train flags...]
set -euo pipefail
bin="$1"; shift
extra=("$@")
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
ir() { # episodes modules mask
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" -q \
    "$bin" train --algo gaps --baseline 0.01 --mask "$3" --modules "$2" -k "$1" --seed 1 --threads 1 \
    --checkpoint-every 100000000 --quiet --out "$tmp/run-$1-$2-$3" "${extra[@]}" >/dev/null 2>&1
  grep -E '^(summary|totals):' "$tmp/cg.out" | head -1 | awk '{print $2}'
}
for modules in 9 100; do
  if [ "$modules" = 9 ]; then short=100; long=400; else short=5; long=15; fi
  for mask in none illegal; do
    a=$(ir "$short" "$modules" "$mask"); b=$(ir "$long" "$modules" "$mask")
    decisions=$(( (long - short) * modules * 50 ))
    printf '%-8s %4s modules  %8.1f instructions per decision\n' "$mask" "$modules" "$(echo "($b - $a) / $decisions" | bc -l)"
  done
done
