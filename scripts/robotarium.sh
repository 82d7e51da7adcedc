#!/usr/bin/env bash
# Runs examples/robotarium_client.py against a local `smpc serve`: sets up a venv with the
# Robotarium Python simulator (target/robotarium-venv), builds smpc, starts the server on a
# free loopback port, writes the scenario, runs the client, stops the server.
#   bash scripts/robotarium.sh [--path ellipse] [--seed 1] [--duration-s 200] [--controller milp]
set -euo pipefail
cd "$(dirname "$0")/.."
path=ellipse; seed=1; duration=200; controller=milp
while [ $# -gt 0 ]; do
  case "$1" in
    --path) path=$2; shift 2;;
    --seed) seed=$2; shift 2;;
    --duration-s) duration=$2; shift 2;;
    --controller) controller=$2; shift 2;;
    *) echo "unknown argument $1" >&2; exit 2;;
  esac
done
venv=target/robotarium-venv
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import rps" 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q robotarium-python-simulator
fi
cargo build --release -q
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')
./target/release/smpc serve --addr "127.0.0.1:$port" > target/robotarium-server.log 2>&1 &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT
for _ in $(seq 1 50); do
  if python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$port/healthz')" 2>/dev/null; then break; fi
  sleep 0.1
done
scenario=target/robotarium-scenario.json
./target/release/smpc scenario --path "$path" --seed "$seed" > "$scenario"
"$venv/bin/python" examples/robotarium_client.py --server "http://127.0.0.1:$port" \
  --scenario "$scenario" --duration-s "$duration" --controller "$controller"
