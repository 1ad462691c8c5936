# Sourced by the two entry scripts: a local venv with the Python packages of tests/python/requirements.txt,
# and a release build of the library, the `membrane` tool and both FMUs.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -c "import fmpy, numpy, pytest, matplotlib" 2>/dev/null; then
  python3 -m venv .venv
  .venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt
fi
cargo build --release --quiet
./target/release/membrane fmu fmu/scenes/miura.toml fmu/scenes/miura_displacement.toml fmu/scenes/zfold.toml >/dev/null
