#!/usr/bin/env bash
# The test command: formatting, lints and every test, in the release profile (the same
# profile as the main job, so HiGHS is built once).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo fmt --all -- --check
cargo clippy --release --workspace --all-targets -- -D warnings
cargo test --release --workspace
