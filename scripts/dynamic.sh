#!/usr/bin/env bash
# Flexible Miura-ori 4x4 dynamics: the slope and the planned force, dynamic and quasi-static,
# CSVs in target/dynamic and docs/figures/miura_dynamic.png.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh

M=target/release/membrane
S=fmu/scenes/miura.toml
D=target/dynamic
mkdir -p "$D"
"$M" plan "$S" --fidelity flexible --mesh 4 --rho-end 0.975 > "$D/plan.csv"
common=(run "$S" --fidelity flexible --mesh 4 --time 10 --step 0.05)
"$M" "${common[@]}" > "$D/qs_slope.csv"
"$M" "${common[@]}" --input "$D/plan.csv" > "$D/qs_plan.csv"
"$M" "${common[@]}" --mode dynamic > "$D/dyn_slope.csv"
"$M" "${common[@]}" --mode dynamic --input "$D/plan.csv" > "$D/dyn_plan.csv"
.venv/bin/python scripts/plot_miura_dynamic.py "$D" docs/figures/miura_dynamic.png
