#!/usr/bin/env bash
# Mesh study of the flexible Miura-ori path (issue 5, Fig. 12): every converged increment for the
# meshes 4x4 ... 10x10 and the rigid path to target/study/miura/*.csv, the table to stdout, and the
# figure docs/figures/miura_mesh_study.png. About 5 minutes on one core.
source "$(dirname "$0")/env.sh"
./target/release/membrane study fmu/scenes/miura.toml --meshes "${MESHES:-4,6,8,10}" --steps 20 --out target/study/miura
.venv/bin/python scripts/plot_miura_study.py --dir target/study/miura --out docs/figures/miura_mesh_study.png
