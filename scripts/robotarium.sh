#!/usr/bin/env bash
# Runs examples/robotarium_client.py against a local `smpc serve`: sets up a venv with the
# Robotarium Python simulator, builds smpc, starts the server on a free loopback port,
# writes the scenario, runs the client, stops the server. The client exits non-zero when the
# simulator counts any error, and so does this script.
#   bash scripts/robotarium.sh [--simulator 2.1|snapshot] [--path ellipse] [--seed 1]
#                              [--duration-s 200] [--controller milp] [--setup-only]
# --setup-only makes the venv and stops (`smpc compare --plant robotarium` runs its python).
# Simulator 2.1.0 (the Robotarium's current one) comes from ../shared/vendor when that copy is
# there, else from its upstream repository at the release commit (SMPC_ROBOTARIUM_COMMIT),
# else, with a warning, the 2019 snapshot on PyPI. The scenario's robot is the simulator's:
# `robotarium-2.1` (wheel base 0.11 m) for 2.1.0, `snapshot` (0.105 m) for the snapshot.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/local_server.sh
simulator=2.1; path=ellipse; seed=1; duration=200; controller=milp; setup_only=false
while [ $# -gt 0 ]; do
  case "$1" in
    --simulator) simulator=$2; shift 2;;
    --path) path=$2; shift 2;;
    --seed) seed=$2; shift 2;;
    --duration-s) duration=$2; shift 2;;
    --controller) controller=$2; shift 2;;
    --setup-only) setup_only=true; shift;;
    *) echo "unknown argument $1" >&2; exit 2;;
  esac
done
vendor=../shared/vendor/robotarium_python_simulator-2.1.0
upstream="git+https://github.com/robotarium/robotarium_python_simulator@${SMPC_ROBOTARIUM_COMMIT:-v2.1.0}"
if [ "$simulator" = 2.1 ]; then
  venv=target/robotarium-2.1-venv
  if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import rps.robotarium as r; r.Robotarium.debug" 2>/dev/null; then
    python3 -m venv "$venv"
    if [ -d "$vendor" ]; then
      # a writable copy under target/ (the vendor copy is read-only; nothing is committed)
      rm -rf target/robotarium-2.1-src && cp -r "$vendor" target/robotarium-2.1-src
      "$venv/bin/pip" install -q target/robotarium-2.1-src
    elif ! "$venv/bin/pip" install -q "$upstream" 2>/dev/null; then
      echo "robotarium.sh: WARNING: simulator 2.1.0 is not available ($vendor missing, $upstream not reachable); using the 2019 PyPI snapshot" >&2
      "$venv/bin/pip" install -q robotarium-python-simulator
      simulator=snapshot
    fi
  fi
  robot=robotarium-2.1
else
  venv=target/robotarium-venv
  if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import rps" 2>/dev/null; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q robotarium-python-simulator
  fi
  robot=snapshot
fi
if $setup_only; then
  echo "robotarium.sh: simulator $simulator in $venv ($venv/bin/python)"
  exit 0
fi
cargo build --release -q
start_local_server target/robotarium-server.log
scenario=target/robotarium-scenario.json
./target/release/smpc scenario --path "$path" --seed "$seed" --robot "$robot" > "$scenario"
# bounded: the simulator's own initialisation loops until the robots reach their starts
limit=$(python3 -c "print(int(300 + 2 * float('$duration')))")
if ! timeout "$limit" "$venv/bin/python" examples/robotarium_client.py \
    --server "http://127.0.0.1:$port" --scenario "$scenario" --duration-s "$duration" \
    --controller "$controller"; then
  echo "robotarium.sh: the client failed or did not end within $limit s" >&2
  exit 1
fi
