#!/usr/bin/env bash
# Set-up command 2: install what is missing, check formatting and lints, build, and run the
# whole test suite. Long studies are `#[ignore]`d tests and criterion benches, not part of
# this run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh --test
rustup component list --installed 2>/dev/null | grep -q '^rustfmt' || rustup component add rustfmt
rustup component list --installed 2>/dev/null | grep -q '^clippy' || rustup component add clippy
cargo fmt --all --check
cargo clippy --workspace --all-targets -- -D warnings
cargo test --workspace --all-targets --no-fail-fast
