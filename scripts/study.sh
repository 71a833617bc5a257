#!/usr/bin/env bash
# Set-up command 1: install what is missing, build, and run the whole study
# (`amb reproduce` on the embedded default rig). Extra arguments go to `amb reproduce`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
cargo build --release -p amb
./target/release/amb reproduce --out amb-report "$@"
