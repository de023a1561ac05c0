#!/usr/bin/env bash
# Every test of the project, from a fresh clone on a machine with the Rust toolchain:
# formatting, lints, and the unit and integration tests (release build: the physics
# tests walk hundreds of steps). Fails loudly on the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== formatting"
cargo fmt --all --check
echo "== lints"
cargo clippy --workspace --all-targets --release -- -D warnings
echo "== tests"
cargo test --workspace --release --all-targets
