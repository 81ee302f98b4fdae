#!/usr/bin/env bash
# Makes the peers' virtual environment (bench/peers/.venv) with pip, then runs the comparison:
#   bench/peers/setup.sh [DATA_DIR] [LENGTH]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
data="${1:-${MOCURVE_DATA:-$repo/../shared/mocap}/bandai1}"
length="${2:-128}"
if [ ! -x "$here/.venv/bin/python" ]; then
  python3 -m venv "$here/.venv"
  "$here/.venv/bin/pip" install -q dtaidistance numpy
fi
(cd "$repo" && cargo build --release --quiet)
"$here/.venv/bin/python" "$here/run.py" --mocurve "$repo/target/release/mocurve" --data "$data" --length "$length"
