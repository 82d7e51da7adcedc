# Sourced by the scripts that run a client against a local `smpc serve`:
#   start_local_server LOG [serve flags...]
# starts ./target/release/smpc serve on a free loopback port with the flags given, its output
# in LOG; sets `port` and `server` (its pid), stops it when the script exits, and waits up
# to 5 s for /healthz.
start_local_server() {
  local log=$1
  shift
  port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')
  ./target/release/smpc serve --addr "127.0.0.1:$port" "$@" > "$log" 2>&1 &
  server=$!
  trap 'kill $server 2>/dev/null || true' EXIT
  for _ in $(seq 1 50); do
    if python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$port/healthz')" 2>/dev/null; then return 0; fi
    sleep 0.1
  done
}
