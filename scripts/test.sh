#!/usr/bin/env bash
# Every test: Rust unit and integration tests (release build), then the fmpy tests on the FMUs.
MEMBRANE_TESTS=1 source "$(dirname "$0")/env.sh"
# The memory-checking test runs the C host under valgrind: install it where it is missing.
if ! command -v valgrind >/dev/null; then
  if [ "$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq valgrind >/dev/null
  else sudo apt-get update -qq && sudo apt-get install -y -qq valgrind >/dev/null; fi
fi
cargo test --release
./target/release/membrane verify
.venv/bin/python -m pytest tests/python -q
