#!/usr/bin/env bash
# validation-set.sh OUT_DIR: the validation set (scripts/validation-set.py) in a virtual environment of its own
# (numpy, pymeshlab from PyPI; VENV overrides /tmp/asplat-validation-venv)
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
VENV=${VENV:-/tmp/asplat-validation-venv}
[ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
"$VENV/bin/python" -c 'import numpy, pymeshlab' 2>/dev/null || "$VENV/bin/pip" install --quiet numpy pymeshlab
"$VENV/bin/python" "$HERE/validation-set.py" "$1" "${ASPLAT_DATA:-$HERE/../../shared/data}"
