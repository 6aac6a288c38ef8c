#!/usr/bin/env bash
# Headless Chromium (Debian's chromium) and playwright-core (npm, pinned by
# tests/report/package-lock.json, into target/node so the clone stays clean;
# it downloads no browser): tests/report.rs opens `strahl compare --report`
# pages in them. Test-only.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v chromium >/dev/null 2>&1 || ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "installing Chromium and Node.js (test-only) ..." >&2
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  packages="chromium"
  command -v node >/dev/null 2>&1 || packages="$packages nodejs"
  command -v npm >/dev/null 2>&1 || packages="$packages npm"
  # shellcheck disable=SC2086 # a list of package names
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq $packages >/dev/null
fi
node_dir="${CARGO_TARGET_DIR:-target}/node"
if [ ! -f "$node_dir/node_modules/playwright-core/package.json" ] \
  || ! cmp -s tests/report/package-lock.json "$node_dir/package-lock.json"; then
  echo "installing playwright-core into $node_dir (test-only) ..." >&2
  mkdir -p "$node_dir"
  cp tests/report/package.json tests/report/package-lock.json "$node_dir/"
  (cd "$node_dir" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error)
fi
