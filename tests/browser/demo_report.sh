#!/usr/bin/env bash
# ctest Browser.DemoReport: the README's demo job (configs/demo.toml) with its outputs
# redirected into the build folder, then its report.html opened in Debian's chromium
# (report_test.mjs: no console errors, the scene's triangles and boundary edges are the
# report's, a screenshot that is not blank). Exit 77 (ctest: skipped) without chromium.
#   tests/browser/demo_report.sh CRUST_BINARY BUILD_DIR
set -euo pipefail
crust=$1
build=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
if [[ ! -x /usr/bin/chromium ]]; then
  echo "SKIPPED: chromium not found at /usr/bin/chromium (tools/setup --browser installs it)"
  exit 77
fi
out="$build/testdata/browser"
rm -rf "$out"
mkdir -p "$out"
"$root/tools/data" data/meshes/bunny00.off >/dev/null
"$crust" run "$root/configs/demo.toml" --force --set "output.path=$out/{stem}.drc" \
  --set "report=$out/{stem}.report.json" --set "html=$out/report.html"
CRUST_NODE_MODULES="$build/viewer/node_modules" node "$root/tests/browser/report_test.mjs" \
  "$out/report.html" "$build/report-screenshot.png"
