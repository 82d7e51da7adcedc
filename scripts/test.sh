#!/usr/bin/env bash
# The test command: formatting, lints and every test, in the release profile (the same
# profile as the main job, so HiGHS is built once), with the optional microlp backend on so
# that the solver comparison is tested too.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
features="smpc/microlp,smpc-formulations/microlp"
cargo fmt --all -- --check
cargo clippy --release --workspace --all-targets --features "$features" -- -D warnings
cargo test --release --workspace --features "$features"
