#!/usr/bin/env bash
# Installs the npm packages kinema's tests use as oracles (scripts/deps-npm.txt) into
# .cache/npm/ inside the checkout. Idempotent and quick when they are present (no npm call at all).
# Needs Node and npm (Debian: nodejs, npm); prints a note and exits 0 without them, so the tests
# that need an oracle skip with a message.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
prefix="$root/.cache/npm"
mapfile -t wanted < <(sed -e 's/#.*//' -e 's/[[:space:]]//g' "$root/scripts/deps-npm.txt" | grep -v '^$')
missing=()
for spec in "${wanted[@]}"; do
  name="${spec%@*}"
  [ -f "$prefix/node_modules/$name/package.json" ] || missing+=("$spec")
done
[ ${#missing[@]} -eq 0 ] && exit 0
if ! command -v npm >/dev/null 2>&1; then
  # Debian 12's own Node and npm (a machine with Node from elsewhere already has npm).
  if [ "$(id -u)" -eq 0 ]; then
    echo "kinema: installing Debian packages: nodejs npm"
    DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
      DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null || true
  fi
  if ! command -v npm >/dev/null 2>&1; then
    echo "kinema: npm is missing; the npm oracles (${missing[*]}) are not installed and their tests skip" >&2
    exit 0
  fi
fi
echo "kinema: installing npm oracles: ${missing[*]}"
mkdir -p "$prefix"
npm install --prefix "$prefix" --no-audit --no-fund --loglevel=error "${missing[@]}" >/dev/null
