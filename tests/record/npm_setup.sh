#!/usr/bin/env bash
# The Node test's set-up (ctest fixture record_node): `npm ci` from package-lock.json into DIR, where
# read_mcap.mjs runs. Skipped when DIR already holds exactly this lock file's install (npm ci would
# delete and refetch it on every run; CI starts from a clean clone, so it always installs there).
set -euo pipefail
src="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
dir="${1:?usage: npm_setup.sh DIR}"
mkdir -p "$dir"
cp "$src/package.json" "$src/package-lock.json" "$src/read_mcap.mjs" "$dir/"
if [ -f "$dir/node_modules/.installed-lock" ] && cmp -s "$dir/node_modules/.installed-lock" "$src/package-lock.json"; then
  echo "node modules up to date in $dir"
  exit 0
fi
command -v npm >/dev/null || { echo "npm not found: install Node 20 (nodejs, npm)" >&2; exit 1; }
cd "$dir"
npm ci --no-audit --no-fund
cp package-lock.json node_modules/.installed-lock
