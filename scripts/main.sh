#!/usr/bin/env bash
# The main job: builds the FMUs, then drives the Miura-ori FMU through fmpy with a 10 s force ramp
# to 12.69 N and writes results/miura_deployment.csv and results/miura_deployment.png.
source "$(dirname "$0")/env.sh"
.venv/bin/python scripts/miura_deployment.py --fmu target/fmu/MiuraOri.fmu --out results "$@"
