#!/usr/bin/env bash
# Thesis Tables 1 and 2 (Chapter 4) and the Monte-Carlo checks of issue 4, by `cib simulate heikkinen`.
# Usage: tools/bench/adjust/run_tables.sh [CIB_BINARY] [OUT_DIR]
set -euo pipefail
CIB=${1:-build/dev/host/cli/cib}
OUT=${2:-/tmp/cib-bench-adjust}
mkdir -p "$OUT"
for noise in 0.5 0.2 0.05 0.02; do
  "$CIB" simulate heikkinen --runs 100 --noise $noise --quiet --json "$OUT/table_$noise.json" > "$OUT/table_$noise.txt"
  "$CIB" simulate heikkinen --runs 100 --noise $noise --rotation-order eq30 --quiet --json "$OUT/table_eq30_$noise.json" > "$OUT/table_eq30_$noise.txt"
  "$CIB" simulate heikkinen --runs 100 --noise $noise --alpha-prior 0.005 --quiet --json "$OUT/prior_$noise.json" > "$OUT/prior_$noise.txt"
done
# Formal precision vs Monte-Carlo spread and sigma0 at 200 runs.
"$CIB" simulate heikkinen --runs 200 --noise 0.2 --quiet --json "$OUT/mc200.json" > "$OUT/mc200.txt"
# Data snooping: 1 % gross errors of 8-20 sigma.
"$CIB" simulate heikkinen --runs 100 --noise 0.2 --gross-fraction 0.01 --snoop --quiet --json "$OUT/snoop.json" > "$OUT/snoop.txt"
# Convergence basin (thesis 4.5): 5 deg in omega, phi, kappa, alpha; 5 cm in r; 0.3 m in the points.
"$CIB" simulate heikkinen --runs 200 --noise 0.2 --perturb-angles 5 --perturb-radius 0.05 --perturb-points 0.3 --quiet \
  --json "$OUT/basin5.json" > "$OUT/basin5.txt"
for a in 8 12 20 30 45 60 90; do
  runs=100; [ "$a" -ge 30 ] && runs=50
  "$CIB" simulate heikkinen --runs $runs --noise 0.2 --perturb-angles $a --perturb-radius 0.05 --perturb-points 0.3 --quiet \
    --json "$OUT/basin$a.json" > "$OUT/basin$a.txt" || true
done
echo "results in $OUT"
