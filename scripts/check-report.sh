#!/usr/bin/env bash
# Render a `ridelab reproduce` report in headless Chromium and write a PNG screenshot,
# to look at the figures as a reader would (not part of CI).
#
#   scripts/check-report.sh [REPORT_DIR] [PNG] [HEIGHT]
#
# REPORT_DIR defaults to `report` (made with `ridelab reproduce --quick` first if it has
# no report.html); PNG defaults to REPORT_DIR/report.png; HEIGHT (px) to the page's full
# height as estimated from the HTML (capped at 30000). Installs Chromium with apt-get if
# it is missing (needs root). The page loads nothing from the network: the browser is
# started with networking features off, and the check fails if report.html refers to
# any http(s) resource.
set -euo pipefail

dir=${1:-report}
png=${2:-$dir/report.png}
here=$(cd "$(dirname "$0")/.." && pwd)

if [[ ! -f $dir/report.html ]]; then
    echo "check-report: no $dir/report.html; running ridelab reproduce --quick" >&2
    (cd "$here" && cargo run --release --quiet -- reproduce --quick --out "$dir")
fi

if grep -Eq '(src|href)="https?:' "$dir/report.html"; then
    echo "check-report: report.html refers to a network resource:" >&2
    grep -Eo '(src|href)="https?:[^"]*"' "$dir/report.html" >&2
    exit 1
fi

browser=$(command -v chromium || command -v chromium-browser || command -v google-chrome || true)
if [[ -z $browser ]]; then
    echo "check-report: installing chromium (apt-get)" >&2
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
    browser=$(command -v chromium)
fi

# Height: the SVGs' heights plus a generous allowance for text and tables.
height=${3:-$(python3 - "$dir/report.html" <<'PY'
import re, sys
html = open(sys.argv[1], encoding="utf-8").read()
svg = sum(int(h) for h in re.findall(r'<svg[^>]*height="(\d+)"', html))
rows = html.count("<tr>") + html.count("<li>") + html.count("<p>")
print(min(30000, int(svg * 1.05 + rows * 45 + 3000)))
PY
)}

profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
abs=$(cd "$(dirname "$dir/report.html")" && pwd)/report.html
png_abs=$(cd "$(dirname "$png")" && pwd)/$(basename "$png")
"$browser" --headless --no-sandbox --disable-gpu --disable-background-networking \
    --disable-component-update --disable-sync --no-first-run --hide-scrollbars \
    --user-data-dir="$profile" --window-size=1400,"$height" \
    --screenshot="$png_abs" "file://$abs" >/dev/null 2>&1
echo "check-report: wrote $png (1400 × $height px)"
