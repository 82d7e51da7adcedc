#!/usr/bin/env bash
# The test command: formatting, lints, the docs, short runs of the real Robotarium Python simulator
# (2.1.0 and the 2019 snapshot) against a local `smpc serve`, HiGHS's own MPS reader on the
# models a short run records, the API contract (Schemathesis and openapi-core against a local
# `smpc serve`), the live page rendered by headless Chromium in a network namespace of its own,
# and every test, all in the release profile (the same profile
# as the main job, so HiGHS is built once), with the optional microlp and CBC backends on so
# that the solver comparisons are tested too.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --with-cbc --with-chromium
features="smpc/microlp,smpc-formulations/microlp,smpc/cbc,smpc-formulations/cbc"
cargo fmt --all -- --check
cargo clippy --release --workspace --all-targets --features "$features" -- -D warnings
# the crates' docs, links included (a surface item whose docs point at an internal one fails)
RUSTDOCFLAGS="-D warnings" cargo doc --release --workspace --no-deps --features "$features" -q
bash scripts/robotarium.sh --simulator 2.1 --duration-s 3
bash scripts/robotarium.sh --simulator snapshot --duration-s 3
bash scripts/mps_check.sh
bash scripts/api_contract.sh --max-examples 300
bash scripts/live_page.sh
cargo test --release --workspace --features "$features"
