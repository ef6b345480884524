#!/usr/bin/env bash
# Screenshot of an HTML page (e.g. an analyze report.html) with headless Chromium, to look at
# what people will see. scripts/setup.sh installs Chromium (the watch status-page test uses it).
#   scripts/screenshot.sh PAGE.html OUT.png [WIDTHxHEIGHT]     default 1200x2000
set -euo pipefail
page="$1"; out="$2"; size="${3:-1200x2000}"
command -v chromium >/dev/null || { echo "screenshot: chromium is not installed (apt-get install chromium)" >&2; exit 1; }
abs="$(cd "$(dirname "$page")" && pwd)/$(basename "$page")"
# --virtual-time-budget lets the page's script draw the first frames of the skeleton viewer.
chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --virtual-time-budget=2000 \
  --window-size="${size/x/,}" --screenshot="$out" "file://$abs" 2>/dev/null
[ -s "$out" ] || { echo "screenshot: chromium wrote nothing" >&2; exit 1; }
echo "$out"
