#!/usr/bin/env bash
# Rebuild src/undulate/outputs/graphics/web/three-viewer.min.js: the parts of three.js that
# viewer.html uses (entry.js), bundled by esbuild into one classic script, since a page
# opened from file:// cannot import ES modules from other files. Pinned versions; the
# output is committed, so neither a build of the wheel nor a run needs npm.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
web="$here/../../src/undulate/outputs/graphics/web"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cp "$here/entry.js" "$work/"
cd "$work"
npm install --silent --no-audit --no-fund three@0.188.0 esbuild@0.28.2
npx esbuild entry.js --bundle --minify --format=iife --global-name=THREE_VIEWER \
  --legal-comments=none --outfile="$web/three-viewer.min.js"
cp node_modules/three/LICENSE "$web/LICENSE-three.txt"
