#!/bin/sh
# Builds the HTML report's JavaScript bundle: OUT/crust-report.js, one classic script with
# three.js, its loaders, 3d-tiles-renderer and the Draco decoder inside.
#
#   src/viewer/build.sh OUT                  e.g. src/viewer/build.sh build/viewer
#   src/viewer/build.sh OUT --install-only   only the npm packages (tools/setup)
#
# The npm packages are installed in OUT/node_modules (never under src/), from the pinned
# package-lock.json, again only when the lock file changed since the last install.
set -eu

if [ $# -lt 1 ] || [ $# -gt 2 ] || { [ $# -eq 2 ] && [ "$2" != "--install-only" ]; }; then
  echo "usage: $0 OUT_DIR [--install-only]" >&2
  exit 2
fi
src=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$1"
out=$(cd "$1" && pwd)

command -v node >/dev/null || { echo "$0: node not found (Node.js 20 or newer is needed)" >&2; exit 1; }
command -v npm >/dev/null || { echo "$0: npm not found" >&2; exit 1; }

cp "$src/package.json" "$src/package-lock.json" "$out/"
stamp="$out/node_modules/.crust-package-lock.json"
if [ ! -d "$out/node_modules" ] || ! cmp -s "$out/package-lock.json" "$stamp"; then
  echo "crust-report: npm ci in $out"
  (cd "$out" && npm ci --no-audit --no-fund)
  cp "$out/package-lock.json" "$stamp"
fi

[ "${2:-}" = "--install-only" ] && exit 0
exec node "$src/build.mjs" "$out"
