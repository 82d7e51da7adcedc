#!/usr/bin/env bash
# The live page (`GET /`) rendered by headless Chromium, inside a network namespace that has
# loopback only (as root: `unshare -n`), so that neither the browser nor the server can reach
# anything else: a local `smpc serve` with one API key, a fleet stepped against it in real
# time (`smpc simulate --server ... --realtime`), a second key's fleet beside it, and the
# page opened with the first key by scripts/check_page.py, which waits until the page shows
# a fleet and checks its screenshot for the robots' colours and its DOM for no trace of the
# second key's fleet. The screenshot is kept in target/live-page/page.png.
#   bash scripts/live_page.sh
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${SMPC_LIVE_NETNS:-}" != 1 ]; then
  exec unshare -n env SMPC_LIVE_NETNS=1 bash "$0" "$@"
fi
ip link set lo up
command -v chromium >/dev/null || { echo "live_page: chromium is missing (scripts/setup.sh --with-chromium)" >&2; exit 1; }
source scripts/local_server.sh
cargo build --release -q
out=target/live-page
rm -rf "$out" && mkdir -p "$out"
key_a=$(python3 -c 'import secrets; print(secrets.token_hex(16))')
key_b=$(python3 -c 'import secrets; print(secrets.token_hex(16))')
printf '%s\n' "$key_a" > "$out/key_a.txt"
printf '%s\n' "$key_b" > "$out/key_b.txt"
printf '%s\n%s\n' "$key_a" "$key_b" > "$out/keys.txt"
# a stream ends after 4 s; the page keeps what it drew last
start_local_server "$out/server.log" --api-key-file "$out/keys.txt" --live-stream-max-s 4
url="http://127.0.0.1:$port"
run() {  # run KEYFILE PATH OUT: a fleet stepped in real time for 16 s
  ./target/release/smpc simulate --server "$url" --api-key-file "$1" --path "$2" \
    --controller milp --duration-s 16 --realtime --time-limit-s 0.02 --out "$3" > "$3.log" 2>&1
}
run "$out/key_a.txt" ellipse "$out/run_a" & sim_a=$!
run "$out/key_b.txt" star "$out/run_b" & sim_b=$!
trap 'kill $server $sim_a $sim_b 2>/dev/null || true' EXIT
# waits (10 tries of at most 2 s) until the live stream of the key in file $1 carries a
# frame, so that Chromium opens the page while both fleets step (a fresh machine's first
# runs can start later than a warm one's)
wait_for_frames() {
  local key
  key=$(cat "$1")
  for _ in $(seq 1 10); do
    if python3 - "$url/v1/live" "$key" <<'PY'
import sys, urllib.request
request = urllib.request.Request(sys.argv[1], headers={"Authorization": "Bearer " + sys.argv[2]})
try:
    with urllib.request.urlopen(request, timeout=2) as stream:
        for line in stream:
            if line.startswith(b"event: frame"):
                sys.exit(0)
except OSError:
    pass
sys.exit(1)
PY
    then return 0; fi
    sleep 0.5
  done
  echo "live_page: no frame of the fleet of $1 within the tries" >&2
  return 1
}
wait_for_frames "$out/key_a.txt"
wait_for_frames "$out/key_b.txt"
python3 scripts/check_page.py "$url/#key=$key_a" "$out"
wait $sim_a $sim_b
