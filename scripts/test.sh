#!/usr/bin/env bash
# Set-up command 2: install what is missing, check formatting and lints, build, and run the
# whole test suite. Long studies are `#[ignore]`d tests and criterion benches, not part of
# this run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh --test
rustup component list --installed 2>/dev/null | grep -q '^rustfmt' || rustup component add rustfmt
rustup component list --installed 2>/dev/null | grep -q '^clippy' || rustup component add clippy
# The suite builds from a clean clone on CI, where incremental compilation's caches only cost
# (measured, the workspace crates' test targets from clean on 2 cores: 225 s without, 260 s with).
export CARGO_INCREMENTAL=0
cargo fmt --all --check
cargo clippy --workspace --all-targets -- -D warnings
cargo test --workspace --all-targets --no-fail-fast
