#!/usr/bin/env bash
# The Python package's tests (CI runs it after the README's test command): a fresh
# virtual environment, the package built by maturin from crates/python and installed
# with pip as a user would, its pytest suite, and the examples. Then Planner Arena
# (`pip install plannerarena`) loads `runner export planner-arena results/compare`
# with its own loader.
#
#   bash scripts/python-test.sh            # venv in target/python-venv
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${PYTHON_VENV:-$PWD/target/python-venv}"
python3 -m venv "$venv"
"$venv/bin/pip" install -q maturin pytest numpy pandas polars plannerarena
"$venv/bin/pip" install -q ./crates/python
# Imported from outside the checkout: the installed package, not the source folder.
(cd "$venv" && "$venv/bin/python" -c "import dubins_avoid; print('dubins_avoid', dubins_avoid.__file__)")
"$venv/bin/python" -m pytest -q crates/python/tests
"$venv/bin/python" examples/python/dubins.py
"$venv/bin/python" examples/python/direct.py
"$venv/bin/python" examples/python/compare.py "$venv/compare_python.png"
cargo build --release -q -p runner
RUNNER="$(scripts/slurm/target-dir.sh)/release/runner" "$venv/bin/python" -m pytest -q crates/runner/tests/python
