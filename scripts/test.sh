#!/usr/bin/env bash
# Every test: Rust unit and integration tests (release build), then the fmpy tests on the FMUs.
source "$(dirname "$0")/env.sh"
cargo test --release
./target/release/membrane verify
.venv/bin/python -m pytest tests/python -q
