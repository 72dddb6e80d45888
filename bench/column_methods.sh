#!/usr/bin/env bash
# Sweeps of each solver method to a constraint violation on the 40-grain column of
# tests/scenes/test_convergence.py (one step; exact answer: the floor carries the weight).
#   bash bench/column_methods.sh [build/wetcd]     -> bench/results/column_methods.txt
set -euo pipefail
exe=$(realpath "${1:-build/wetcd}")
out=$(realpath bench/results)/column_methods.txt
work=$(mktemp -d)
cd "$work"
python3 - <<'PY'
N, R = 40, 0.5
rows = ",\n    ".join(f"[0, 0, {R + 2 * R * k}, {R}]" for k in range(N))
open("column.yaml", "w").write(f"""name: column
domain: {{min: [-2, -2, 0], max: [2, 2, {2 * R * N + 4}]}}
gravity: [0, 0, -1]
particles:
  density: 1
  list: [
    {rows}]
walls:
  - {{name: floor, point: [0, 0, 0], normal: [0, 0, 1]}}
contact: {{friction: 0.3}}
solver: {{max_iterations: 20000}}
time: {{dt: 0.01, steps: 1}}
output: {{every: 1}}
""")
PY
W=$(python3 -c "import math; print(40 * 4 / 3 * math.pi * 0.125)")
echo "tolerance variant sweeps violation floor/weight-1" > "$out"
for tol in 1e-6 1e-8; do
  for v in solver.method=nlgs solver.relaxation=1.3 solver.relaxation=1.8 solver.method=nncg solver.method=apgd; do
    "$exe" run column.yaml --output o --set solver.criterion=violation --set solver.violation_tolerance=$tol \
      --set solver.check_every=1 --set $v > /dev/null
    python3 -c "
import csv; r = list(csv.DictReader(open('o/series.csv')))[-1]
print('$tol $v', r['iterations'], r['constraint_violation'], '%.2e' % (float(r['wall.floor.force']) / $W - 1))" >> "$out"
  done
done
cat "$out"
rm -rf "$work"
