#!/usr/bin/env bash
# Rebuild docs/ui/points_mean.png, the README's picture of the MLflow UI: the chart of
# points_mean for cmac_model against cmac_q, as the URL the sweep summary prints opens it.
#
#   docs/ui/screenshot.sh [TRACKING_URI [EXPERIMENT]]
#
# Without a store: runs a small quick grid (cmac_model, cmac_q vs Opponent(1), 1 player,
# 3 seeds; about 2 minutes on 2 cores) into a temporary one. Starts `mlflow server` on a free
# port of 127.0.0.1, drives headless Chromium there (docs/ui/screenshot.py) and stops the
# server. Needs (not in CI): apt-get install chromium chromium-driver; pip install selenium.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=docs/ui/points_mean.png
work=$(mktemp -d)
server=""
cleanup() {
    if [ -n "$server" ]; then  # the server's process group (uvicorn and its workers too)
        kill -- "-$server" 2>/dev/null || true
        wait "$server" 2>/dev/null || true
    fi
    rm -rf "$work"
}
trap cleanup EXIT

uri=${1:-}
experiment=${2:-soccer}
if [ -z "$uri" ]; then
    uri="sqlite:///$work/mlflow.db"
    nice -n 10 python launch.py -m learner=cmac_model,cmac_q opponent.pr=1 team.size=1 protocol=quick seeds=3 \
        mlflow.tracking_uri="$uri" mlflow.experiment="$experiment"
fi

port=$(python -c "import socket; s = socket.socket(); s.bind(('127.0.0.1', 0)); print(s.getsockname()[1])")
# (no job runner: the UI needs none, and it would start a dozen worker processes)
MLFLOW_SERVER_ENABLE_JOB_EXECUTION=false setsid mlflow server --backend-store-uri "$uri" \
    --host 127.0.0.1 --port "$port" --workers 1 > "$work/server.log" 2>&1 &
server=$!
for _ in $(seq 240); do
    if python -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$port/health', timeout=2)" 2>/dev/null; then
        break
    fi
    kill -0 "$server" 2>/dev/null || { cat "$work/server.log" >&2; exit 1; }
    sleep 0.5
done
python docs/ui/screenshot.py "$uri" "$experiment" "http://127.0.0.1:$port" "$work/shot.png"
# keep the committed picture small: 8-bit palette (a chart has few colours)
python -c "
import sys
from PIL import Image
Image.open(sys.argv[1]).convert('RGB').quantize(colors=64).save(sys.argv[2], optimize=True)
" "$work/shot.png" "$out"
echo "wrote $out ($(du -k "$out" | cut -f1) KB)"
