#!/usr/bin/env bash
# Vendor the JavaScript the static book serves itself: nothing on a CDN is reachable when the
# book is read offline (or checked in CI), so MathJax 3 and the ipywidgets HTML manager are
# installed from the npm registry (exact versions in tools/js/package-lock.json) and copied
# into book/_vendor/ (git-ignored), which _config.yml lists in html_static_path. axe-core, which
# the browser check (tools/check_site.py) injects into each page it checks, goes to
# tools/js/vendor/ (git-ignored) instead: it is a tool of the check, never served with the book.
set -euo pipefail
cd "$(dirname "$0")/.."
dest=book/_vendor
stamp="$dest/.stamp"
axe_dest=tools/js/vendor
want=$(sha256sum tools/js/package-lock.json tools/vendor_js.sh | sha256sum | cut -c1-16)
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] && [ -f "$axe_dest/axe.min.js" ]; then
  exit 0  # already vendored from this lock file
fi
command -v npm >/dev/null || { echo "vendor_js.sh: npm is needed to vendor MathJax and the widget JavaScript (apt-get install npm)." >&2; exit 1; }
(cd tools/js && npm ci --no-audit --no-fund --ignore-scripts --loglevel=error >/dev/null)
tmp=$(mktemp -d "$dest.tmp.XXXX")
trap 'rm -rf "$tmp"' EXIT
mj=tools/js/node_modules/mathjax/es5
wm=tools/js/node_modules/@jupyter-widgets/html-manager/dist
mkdir -p "$tmp/mathjax" "$tmp/widgets"
# MathJax: the combined TeX+MathML/CHTML component, and what it loads on demand (TeX
# extensions such as \boldsymbol, fonts, the menu's accessibility parts)
cp "$mj/tex-mml-chtml.js" "$tmp/mathjax/"
for d in input output ui a11y adaptors sre; do cp -r "$mj/$d" "$tmp/mathjax/"; done
# ipywidgets: embed.js (no require.js needed for the built-in widgets) and the font files it
# asks for relative to its own URL
cp "$wm"/embed.js "$wm"/embed.js.LICENSE.txt "$tmp/widgets/"
cp "$wm"/*.woff "$wm"/*.woff2 "$wm"/*.ttf "$wm"/*.eot "$wm"/*.svg "$tmp/widgets/"
# axe-core: the one-file build the check injects with Playwright's add_script_tag, and its licence
mkdir -p "$axe_dest"
cp tools/js/node_modules/axe-core/axe.min.js tools/js/node_modules/axe-core/LICENSE "$axe_dest/"
rm -rf "$dest"
mv "$tmp" "$dest"
trap - EXIT
echo "$want" > "$stamp"
echo "vendored MathJax and the widget manager into $dest ($(du -sh "$dest" | cut -f1)), axe-core into $axe_dest ($(du -sh "$axe_dest" | cut -f1))"
