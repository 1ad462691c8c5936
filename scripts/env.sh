# Sourced by the two entry scripts: a local venv with the Python packages of
# tests/python/requirements.txt (the main job) or, with MEMBRANE_TESTS=1, of
# tests/python/requirements-test.txt (the tests: also pytest and the VTK library), and a release
# build of the library, the `membrane` tool and the four FMUs. Prints the time each part took.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
req=tests/python/requirements.txt
imports="fmpy, numpy, matplotlib"
if [ "${MEMBRANE_TESTS:-0}" = 1 ]; then
  req=tests/python/requirements-test.txt
  imports="$imports, pytest, vtk, libcosimpy"
fi
t0=$SECONDS
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import $imports" 2>/dev/null; then
  echo "setting up .venv ($req) ..." >&2
  [ -x .venv/bin/python ] || python3 -m venv .venv
  .venv/bin/python -m pip install --quiet --disable-pip-version-check -r "$req"
fi
t1=$SECONDS
echo "building (cargo build --release) ..." >&2
cargo build --release --quiet
./target/release/membrane fmu fmu/scenes/miura.toml fmu/scenes/miura_displacement.toml fmu/scenes/zfold.toml fmu/scenes/miura_sheet.toml >/dev/null
echo "venv $((t1 - t0)) s, build $((SECONDS - t1)) s" >&2
