#!/usr/bin/env bash
# Sweeps of each solver method to a constraint violation on the 40-grain column of
# tests/scenes/column_40.yaml (one step; exact answer: the floor carries the weight).
#   bash bench/column_methods.sh [build/wetcd]     -> bench/results/column_methods.txt
set -euo pipefail
exe=$(realpath "${1:-build/wetcd}")
out=$(realpath bench/results)/column_methods.txt
scene=$(realpath tests/scenes/column_40.yaml)
work=$(mktemp -d)
cd "$work"
W=$(python3 -c "import math; print(40 * 4 / 3 * math.pi * 0.125)")
echo "tolerance variant sweeps violation floor/weight-1" > "$out"
for tol in 1e-6 1e-8; do
  for v in solver.method=nlgs solver.relaxation=1.3 solver.relaxation=1.8 solver.method=nncg solver.method=apgd; do
    "$exe" run "$scene" --output o --set solver.criterion=violation --set solver.violation_tolerance=$tol \
      --set solver.check_every=1 --set $v > /dev/null
    python3 -c "
import csv; r = list(csv.DictReader(open('o/series.csv')))[-1]
print('$tol $v', r['iterations'], r['constraint_violation'], '%.2e' % (float(r['wall.floor.force']) / $W - 1))" >> "$out"
  done
done
cat "$out"
rm -rf "$work"
