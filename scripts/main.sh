#!/usr/bin/env bash
# The main job: builds the FMUs, then drives the Miura-ori FMU through fmpy with a 10 s force ramp
# to 12.69 N (flexible 8x8, 1000 steps of 10 ms, with the rigid-panel model as reference) and writes
# results/miura_deployment.{csv,png}, the ParaView series results/paraview/MiuraOri.pvd and the
# picture results/miura_deployment_membrane.png. Prints the venv, build and run times.
source "$(dirname "$0")/env.sh"
t_run=$SECONDS
.venv/bin/python scripts/miura_deployment.py --fmu target/fmu/MiuraOri.fmu --out results "$@"
echo "run $((SECONDS - t_run)) s" >&2
