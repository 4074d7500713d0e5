#!/bin/sh
# Install OpenFOAM (ESI v1912, Debian package `openfoam`) for the integration test
# tests/outputs/cfd/test_openfoam_integration.py, and print the environment it needs.
#
# Usage (as root, Debian 12 / Ubuntu):   sh .ci/openfoam.sh
#        then in the test shell:        export WM_PROJECT_DIR=/usr/share/openfoam
#
# The package puts the binaries (blockMesh, snappyHexMesh, moveMesh, surfaceCheck)
# in /usr/bin and the libraries in /usr/lib, so PATH and LD_LIBRARY_PATH need no
# change.  The binaries only need WM_PROJECT_DIR to find etc/controlDict and the
# #includeEtc files; without it they stop with
#   "Could not find mandatory etc entry (mode=ugo) 'controlDict'".
# Do not source /usr/share/openfoam/etc/bashrc: in this package it calls helper
# scripts (bin/foamEtcFile, bin/foamCleanPath) that are not installed.
# The test sets WM_PROJECT_DIR itself when it is unset and the package is present.
# About 20 s on a CI runner (112 MB download, 511 MB installed).
set -eu

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    SUDO="sudo"
fi

start=$(date +%s)
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq openfoam
end=$(date +%s)
echo "openfoam installed in $((end - start)) s" >&2

for tool in blockMesh snappyHexMesh moveMesh surfaceCheck; do
    command -v "$tool" >/dev/null || { echo "missing $tool after install" >&2; exit 1; }
done
test -f /usr/share/openfoam/etc/controlDict

# Environment for later steps: GitHub Actions reads $GITHUB_ENV; elsewhere `eval "$(sh .ci/openfoam.sh)"`.
echo "export WM_PROJECT_DIR=/usr/share/openfoam"
if [ -n "${GITHUB_ENV:-}" ]; then
    echo "WM_PROJECT_DIR=/usr/share/openfoam" >> "$GITHUB_ENV"
fi
