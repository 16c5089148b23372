#!/usr/bin/env bash
# Check a ridelab report (`ridelab reproduce` or `ridelab compare`) as a reader sees it:
# render report.html in headless Chromium and fail if any text of a figure leaves the
# figure, any legend text leaves its legend box, a legend box covers a plot area, or two
# texts of one figure overlap; optionally write a PNG screenshot.
#
#   scripts/check-report.sh [--no-install] [REPORT_DIR] [PNG] [HEIGHT]
#
# REPORT_DIR defaults to `report` (made with `ridelab reproduce --quick` first if it has
# no report.html). With PNG, also a screenshot of the whole page (1400 px wide, HEIGHT px
# high, by default the page's height as estimated from the HTML, capped at 30000).
#
# How: a copy of report.html gets a script that measures, after layout, the bounding box
# of every SVG <text> (getBoundingClientRect, in the SVG's viewBox units) against the
# viewBox, against the rect.legend-box of its g.legend, and against the other texts, and
# every legend box against the figure's rect.plot-area; it writes its verdict into the
# DOM, which Chromium prints with --dump-dom. Tolerance 0.5 px (1 px² for overlaps).
#
# Chromium: `chromium`, `chromium-browser` or `google-chrome` on PATH; if none, it is
# installed with apt-get (needs root) unless --no-install is given, in which case the
# script exits with status 77 ("skipped"). The page loads nothing from the network: the
# browser runs with networking features off, and the check fails if report.html refers
# to any http(s) resource. Exit status: 0 all texts fit, 1 a check failed, 2 bad usage,
# 77 skipped (no browser and --no-install).
set -euo pipefail

install=1
if [[ ${1:-} == --no-install ]]; then
    install=0
    shift
fi
dir=${1:-report}
png=${2:-}
here=$(cd "$(dirname "$0")/.." && pwd)

if [[ ! -f $dir/report.html ]]; then
    if [[ $# -ge 1 ]]; then
        echo "check-report: no $dir/report.html" >&2
        exit 2
    fi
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
    if [[ $install == 0 ]]; then
        echo "check-report: no Chromium on PATH; skipped (install it with apt-get install -y chromium)" >&2
        exit 77
    fi
    echo "check-report: installing chromium (apt-get)" >&2
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
    browser=$(command -v chromium)
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run_browser() {
    "$browser" --headless --no-sandbox --disable-gpu --disable-background-networking \
        --disable-component-update --disable-sync --no-first-run --hide-scrollbars \
        --user-data-dir="$work/profile" "$@" 2>/dev/null
}

# the page with the measuring script (in the report's folder, so relative links resolve)
abs_dir=$(cd "$dir" && pwd)
page="$abs_dir/.check-report-$$.html"
trap 'rm -rf "$work" "$page"' EXIT
script=$(cat <<'JS'
<script>
(function () {
  const tol = 0.5, fails = [];
  let texts = 0, legends = 0, figures = 0;
  const fmt = b => [b.x0, b.y0, b.x1, b.y1].map(v => v.toFixed(1)).join(" ");
  const inter = (a, b) => Math.max(0, Math.min(a.x1, b.x1) - Math.max(a.x0, b.x0)) *
                          Math.max(0, Math.min(a.y1, b.y1) - Math.max(a.y0, b.y0));
  for (const svg of document.querySelectorAll("figure svg, body > main > svg")) {
    figures++;
    const fig = svg.closest("figure");
    const name = fig && fig.id ? fig.id : "figure " + figures;
    const vb = svg.viewBox.baseVal;
    const s = svg.getBoundingClientRect();
    const kx = vb.width / s.width, ky = vb.height / s.height;
    const box = el => {
      const r = el.getBoundingClientRect();
      return { x0: (r.left - s.left) * kx + vb.x, y0: (r.top - s.top) * ky + vb.y,
               x1: (r.right - s.left) * kx + vb.x, y1: (r.bottom - s.top) * ky + vb.y };
    };
    const placed = [];
    for (const t of svg.querySelectorAll("text")) {
      const label = t.textContent.trim();
      if (!label) continue;
      texts++;
      const b = box(t);
      if (b.x0 < vb.x - tol || b.y0 < vb.y - tol ||
          b.x1 > vb.x + vb.width + tol || b.y1 > vb.y + vb.height + tol)
        fails.push(`${name}: text "${label}" [${fmt(b)}] leaves the figure [0 0 ${vb.width} ${vb.height}]`);
      const g = t.closest("g.legend");
      if (g) {
        const r = box(g.querySelector("rect.legend-box"));
        if (b.x0 < r.x0 - tol || b.y0 < r.y0 - tol || b.x1 > r.x1 + tol || b.y1 > r.y1 + tol)
          fails.push(`${name}: legend text "${label}" [${fmt(b)}] overflows its box [${fmt(r)}]`);
      }
      for (const p of placed)
        if (inter(p.b, b) > 1)
          fails.push(`${name}: text "${label}" [${fmt(b)}] overlaps "${p.label}" [${fmt(p.b)}]`);
      placed.push({ label, b });
    }
    const areas = [...svg.querySelectorAll("rect.plot-area")].map(box);
    for (const r of svg.querySelectorAll("g.legend rect.legend-box")) {
      legends++;
      const rb = box(r);
      for (const a of areas)
        if (inter(rb, a) > 1)
          fails.push(`${name}: a legend box [${fmt(rb)}] covers a plot area [${fmt(a)}]`);
    }
  }
  const pre = document.createElement("pre");
  pre.id = "check-report-verdict";
  pre.textContent = (fails.length ? "FAIL\n" + fails.join("\n") : "OK") +
    `\nchecked ${texts} texts and ${legends} legends in ${figures} figures`;
  document.body.appendChild(pre);
})();
</script>
JS
)
# the page up to </body>, the script, the end
{
    sed '/<\/body>/,$d' "$dir/report.html"
    printf '%s\n</body>\n</html>\n' "$script"
} > "$page"

dom=$(run_browser --window-size=1400,1000 --virtual-time-budget=15000 --dump-dom "file://$page")
verdict=$(printf '%s\n' "$dom" | sed -n '/<pre id="check-report-verdict">/,/<\/pre>/p' |
    sed -e 's/.*<pre id="check-report-verdict">//' -e 's/<\/pre>.*//' \
        -e 's/&lt;/</g' -e 's/&gt;/>/g' -e 's/&quot;/"/g' -e 's/&amp;/\&/g')
if [[ -z $verdict ]]; then
    echo "check-report: Chromium produced no verdict (did the page load?)" >&2
    exit 1
fi
printf 'check-report: %s: %s\n' "$dir/report.html" "$(printf '%s\n' "$verdict" | tail -n 1)"
if [[ $(printf '%s\n' "$verdict" | head -n 1) != OK ]]; then
    printf "%s\n" "$verdict" | sed -e 1d -e "\$d" >&2
    exit 1
fi

if [[ -n $png ]]; then
    # Height: the SVGs' heights plus a generous allowance for text and tables.
    height=${3:-$(awk '
        { while (match($0, /<svg[^>]*height="[0-9]+"/)) {
              s = substr($0, RSTART, RLENGTH); sub(/.*height="/, "", s); sub(/"/, "", s)
              svg += s; $0 = substr($0, RSTART + RLENGTH) } }
        /<tr>|<li>|<p>/ { rows++ }
        END { h = int(svg * 1.05 + rows * 45 + 3000); print (h > 30000 ? 30000 : h) }
    ' "$dir/report.html")}
    png_abs=$(cd "$(dirname "$png")" && pwd)/$(basename "$png")
    run_browser --window-size=1400,"$height" --screenshot="$png_abs" "file://$abs_dir/report.html" >/dev/null
    echo "check-report: wrote $png (1400 × $height px)"
fi
