#!/usr/bin/env bash
# The main job on bundled data: installs what is missing, builds Release, runs `kinema demo`.
# Usage: scripts/demo.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
"$root/scripts/install-deps.sh"
jobs="$(nproc 2>/dev/null || echo 2)"
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs" --target kinema >/dev/null
exec "$root/build/release/apps/kinema/kinema" demo
