#!/usr/bin/env bash
# Records the models of a short run (`smpc simulate --record-models`, relative gap 0) and has
# HiGHS's own MPS reader (highspy, in a venv under target/) read every file and find the
# recorded optimum again (scripts/mps_check.py).
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/highspy-venv
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import highspy" 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q highspy
fi
cargo build --release -q
# both formulations: the enumerated one (binaries only; the star's robots meet within 10 s)
# and the linearised one (continuous columns, products, every sample solved)
# (the linearised one with HiGHS alone: its assignment search settles most models first)
for formulation in enumerated linearised; do
  dir=target/mps-check-$formulation
  rm -rf "$dir"
  extra=()
  [ "$formulation" = linearised ] && extra=(--max-assignments 0)
  ./target/release/smpc simulate --path star --duration-s 20 --formulation "$formulation" \
    --mip-rel-gap 0 --time-limit-s 1 "${extra[@]}" --record-models "$dir" --out "$dir-run" > /dev/null
  "$venv/bin/python" scripts/mps_check.py "$dir"
done
