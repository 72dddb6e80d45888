#!/usr/bin/env bash
# Second README command: set up, build and run every test (GoogleTest and pytest, via CTest).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
bash scripts/setup_venv.sh
cd build
ctest --output-on-failure --timeout 900 -j 2
