#!/usr/bin/env bash
# The test command: formatting, lints, a short run of the real Robotarium Python simulator
# against a local `smpc serve`, and every test, all in the release profile (the same profile
# as the main job, so HiGHS is built once), with the optional microlp backend on so that the
# solver comparison is tested too.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
features="smpc/microlp,smpc-formulations/microlp"
cargo fmt --all -- --check
cargo clippy --release --workspace --all-targets --features "$features" -- -D warnings
bash scripts/robotarium.sh --duration-s 3
cargo test --release --workspace --features "$features"
