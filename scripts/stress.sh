#!/usr/bin/env bash
# Flexible Miura-ori dynamics, the 10 s slope on 4x4, 6x6, 8x8 and 10x10 meshes: rho(t) and the
# von Mises fields at 0.2, 1, 5 and 10 s (target/stress/<n>x<n>/), the peak and where it sits
# (target/stress/peaks.txt), and docs/figures/miura_vm.png (the 8x8 fields) and
# docs/figures/miura_dynamic_mesh.png (rho(t) against the mesh).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh

M=target/release/membrane
S=fmu/scenes/miura.toml
D=target/stress
mkdir -p "$D"
: > "$D/peaks.txt"
for n in ${MESHES:-4 6 8 10}; do
  mkdir -p "$D/${n}x${n}"
  "$M" run "$S" --fidelity flexible --mode dynamic --mesh "$n" --time 10 --step 0.05 \
    --stress-at 0.2,1,5,10 --stress-dir "$D/${n}x${n}" > "$D/${n}x${n}/rho.csv" 2> "$D/${n}x${n}/log.txt"
  { echo "mesh ${n}x${n}"; grep -E "^t = |wall time" "$D/${n}x${n}/log.txt"; } >> "$D/peaks.txt"
done
.venv/bin/python scripts/plot_miura_stress.py "$D" docs/figures
cat "$D/peaks.txt"
