#!/usr/bin/env bash
# Installs the Debian packages of scripts/deps-debian.txt that are missing: its [build] and
# [libraries] sections (what building and running kinema needs), and with --tests its [tests]
# section too (test oracles, benchmark peers, clang). Idempotent and quick when everything is
# present (no apt call at all). Needs root (or sudo) only when installing.
# Usage: scripts/install-deps.sh [--tests]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
sections="build libraries"
case "${1:-}" in
  --tests) sections="build libraries tests" ;;
  "") ;;
  *) echo "usage: scripts/install-deps.sh [--tests]" >&2; exit 2 ;;
esac
mapfile -t wanted < <(awk -v want=" $sections " '
  { sub(/#.*/, ""); gsub(/[[:space:]]/, "") }
  /^\[.*\]$/ { section = substr($0, 2, length($0) - 2); next }
  $0 != "" && index(want, " " section " ") { print }' "$here/deps-debian.txt")
missing=()
for pkg in "${wanted[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$pkg")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "kinema: installing Debian packages: ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
    echo "kinema: missing packages (${missing[*]}) and not root; install them and rerun" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
