#!/usr/bin/env bash
# POV-Ray 3.7 (Debian's povray): renders the scenes `strahl export --to
# povray` writes, in tests/export.rs. Test-only.
set -euo pipefail
if ! command -v povray >/dev/null 2>&1; then
  echo "installing POV-Ray 3.7 (test-only) ..." >&2
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq povray >/dev/null
fi
