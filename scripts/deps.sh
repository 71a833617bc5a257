#!/usr/bin/env bash
# Installs the system packages amb needs on Debian (OpenBLAS provides BLAS + LAPACK for the
# `lapack` crate and clarabel); with `--test` also Chromium, which renders the report
# headless in the test suite. Idempotent; uses sudo only when not root.
set -euo pipefail
need=()
pkgs=(libopenblas-dev pkg-config)
if [ "${1:-}" = "--test" ]; then pkgs+=(chromium); fi
for pkg in "${pkgs[@]}"; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need+=("$pkg")
done
if [ ${#need[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  echo "installing: ${need[*]}" >&2
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}" >/dev/null
fi
command -v cargo >/dev/null || { echo "cargo not found: install Rust with rustup first" >&2; exit 1; }
