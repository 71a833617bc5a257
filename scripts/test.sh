#!/usr/bin/env bash
# Set-up command 2: install what is missing, build, and run the whole test suite.
# Long studies are `#[ignore]`d tests and criterion benches, not part of this run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
cargo test --workspace --all-targets --no-fail-fast
