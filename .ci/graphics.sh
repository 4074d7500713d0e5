#!/usr/bin/env bash
# The real consumers of the glTF and USD outputs, for tests/outputs/graphics (graphics_tools.py
# finds them under .tools/, which git ignores):
# - Blender 4.5 LTS as a Python module, in an environment of its own: bpy 4.5 pins numpy < 2
#   (the project's environment has numpy 2) and needs Python 3.11;
# - the Khronos glTF-Validator, npm package gltf-validator, run by node;
# - Debian's Chromium and npm playwright-core (14 MB; PyPI's playwright bundles its own node,
#   168 MB) that drives it, for viewer.html (tests/outputs/graphics/test_viewer.py).
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p .tools
py="$(command -v python3.11 || command -v python3)"
[ -x .tools/blender/bin/python ] || "$py" -m venv .tools/blender
.tools/blender/bin/pip install --quiet 'bpy==4.5.*'
if ! command -v npm >/dev/null 2>&1; then
  apt-get update -qq && apt-get install -y -qq nodejs npm >/dev/null
fi
if ! command -v chromium >/dev/null 2>&1; then
  apt-get update -qq && apt-get install -y -qq chromium >/dev/null
fi
npm install --silent --no-audit --no-fund --prefix .tools gltf-validator@2.0.0-dev.3.10 \
  playwright-core@1.66.1
