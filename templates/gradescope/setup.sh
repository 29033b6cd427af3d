#!/usr/bin/env bash
# kinegrade's Gradescope autograder, set up once when Gradescope builds the autograder image.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends python3 python3-venv python3-pip bubblewrap util-linux ca-certificates
PY=python3
if ! python3 -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    apt-get install -y --no-install-recommends python3.11 python3.11-venv   # kinegrade needs Python 3.11 or newer
    PY=python3.11
fi
"$PY" -m venv /autograder/kinegrade-venv
/autograder/kinegrade-venv/bin/pip install --no-cache-dir -r /autograder/source/requirements.txt
