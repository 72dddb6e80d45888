#!/usr/bin/env bash
# Create (if missing) the Python virtual environment .venv at the repository root and install the
# post-processing package wetcd_post (postproc/) with its requirements. Idempotent: when the stamp
# file is newer than postproc/requirements.txt and postproc/pyproject.toml, pip is skipped.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
REQ="$ROOT/postproc/requirements.txt"
PYPROJECT="$ROOT/postproc/pyproject.toml"
STAMP="$VENV/.wetcd_post.stamp"
PYTHON="${PYTHON:-python3}"

if [[ ! -x "$VENV/bin/python" ]]; then
    echo "setup_venv: creating $VENV with $("$PYTHON" --version 2>&1)"
    "$PYTHON" -m venv "$VENV"
    rm -f "$STAMP"
fi

if [[ -f "$STAMP" && "$STAMP" -nt "$REQ" && "$STAMP" -nt "$PYPROJECT" ]]; then
    exit 0
fi

echo "setup_venv: installing Python requirements into $VENV"
"$VENV/bin/python" -m pip install -q --disable-pip-version-check -r "$REQ"
"$VENV/bin/python" -m pip install -q --disable-pip-version-check -e "$ROOT/postproc"
touch "$STAMP"
echo "setup_venv: done"
