#!/usr/bin/env bash
# Checks api/openapi.yaml against a live `smpc serve` (loopback, one API key): Schemathesis
# (--checks all, every phase, the cross-field rules of the document's descriptions applied by
# api/contract/hooks.py) and openapi-core on a real response of every operation
# (api/contract/responses.py). Fails on any failure of any class.
#   bash scripts/api_contract.sh [--max-examples 300] [--seed 1]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/local_server.sh
max_examples=300; seed=1
while [ $# -gt 0 ]; do
  case "$1" in
    --max-examples) max_examples=$2; shift 2;;
    --seed) seed=$2; shift 2;;
    *) echo "unknown argument $1" >&2; exit 2;;
  esac
done
venv=target/api-contract-venv
if [ ! -x "$venv/bin/st" ] || ! "$venv/bin/python" -c "import openapi_core, schemathesis" 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q "schemathesis==4.32.5" "openapi-core==0.23.1"
fi
cargo build --release -q
out=target/api-contract
mkdir -p "$out"
key=$(python3 -c 'import secrets; print(secrets.token_hex(16))')
printf '%s\n' "$key" > "$out/keys.txt"
# a live stream (GET /v1/live) ends after 1 s, so that every call of it answers whole
start_local_server "$out/server.log" --api-key-file "$out/keys.txt" --live-stream-max-s 1
url="http://127.0.0.1:$port"
"$venv/bin/python" api/contract/responses.py --url "$url" --key "$key" --spec api/openapi.yaml
# bounded: a run that does not end within 30 minutes fails
SCHEMATHESIS_HOOKS=hooks PYTHONPATH=api/contract timeout 1800 "$venv/bin/st" run api/openapi.yaml \
  --url "$url" -H "Authorization: Bearer $key" --checks all --max-examples "$max_examples" \
  --seed "$seed" --workers 1 --request-timeout 10 --no-color --generation-database none \
  --report junit --report-dir "$out/report" | tee "$out/schemathesis.txt"
