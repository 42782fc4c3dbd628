#!/usr/bin/env bash
# Browser test of report.html: opens the reports of paper, thruster-fault, a
# 20-run paper-mc campaign, a two-folder comparison, an early end and a
# hostile scenario in headless Chromium (Debian's `chromium`), every network
# request blocked; see test_report.py for the checks. Screenshots go to
# target/browser/. Needs python3 (with venv) and /usr/bin/chromium; pip
# installs the pinned packages of requirements.txt into target/browser-venv
# (playwright drives the system browser; its own browser download is not used).
#
#   bash tests/browser/run.sh            uses target/debug/auvtrack (built if missing)
#   AUVTRACK_BIN=target/release/auvtrack bash tests/browser/run.sh
set -euo pipefail
cd "$(dirname "$0")/../.."

bin=${AUVTRACK_BIN:-target/debug/auvtrack}
if [ ! -x "$bin" ]; then
  cargo build -p auvtrack
fi
chromium=${AUVTRACK_CHROMIUM:-/usr/bin/chromium}
if [ ! -x "$chromium" ]; then
  echo "tests/browser/run.sh: no Chromium at $chromium (Debian: apt-get install -y chromium)" >&2
  exit 1
fi

venv=target/browser-venv
if ! "$venv/bin/python" -c "import playwright, pytest" 2>/dev/null ||
   ! cmp -s tests/browser/requirements.txt "$venv/requirements.txt"; then
  rm -rf "$venv"
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check -r tests/browser/requirements.txt
  cp tests/browser/requirements.txt "$venv/requirements.txt"
fi

out=target/browser
mkdir -p "$out"
AUVTRACK_BIN="$(realpath "$bin")" AUVTRACK_BROWSER_OUT="$out" AUVTRACK_CHROMIUM="$chromium" \
  "$venv/bin/python" -m pytest -q -s -p no:cacheprovider tests/browser/test_report.py "$@"
