#!/usr/bin/env bash
# First README command: set up, build, run the default scene (input/deposition.yaml) and draw
# its figures (out/deposition/series.png and the last snapshot's PNG).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
bash scripts/setup_venv.sh
build/wetcd run input/deposition.yaml --output out/deposition
.venv/bin/python -m wetcd_post report out/deposition
