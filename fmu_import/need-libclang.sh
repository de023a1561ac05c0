#!/usr/bin/env bash
# The importers the main command and the tests load the FMUs with (the fmi crate's
# fmi-sys) run bindgen at build time, which needs libclang. Installs Debian's
# libclang-dev when no libclang is found (the FMU itself never needs it).
set -euo pipefail
if [ -n "${LIBCLANG_PATH:-}" ] || ls /usr/lib/llvm-*/lib/libclang.so /usr/lib/x86_64-linux-gnu/libclang-*.so* >/dev/null 2>&1; then
    exit 0
fi
echo "== installing libclang-dev (bindgen, for the fmi importer crate)"
if [ "$(id -u)" -ne 0 ] && ! command -v sudo >/dev/null; then
    echo "libclang is missing: install Debian's libclang-dev, or set LIBCLANG_PATH" >&2
    exit 1
fi
SUDO=$([ "$(id -u)" -eq 0 ] || echo sudo)
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq libclang-dev >/dev/null
