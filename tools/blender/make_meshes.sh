#!/usr/bin/env bash
# Regenerate meshes/visual/*.dae and meshes/collision/*.dae from the DH table.
#
#   tools/blender/make_meshes.sh [--dh config/lirl15_dh.yaml] [--out meshes]
#                                [--preview PNG [PREVIEW_ARGS...]]
#
# 1. dh_geometry.py (project python, imports dq_fk): each body's joint axes in
#    its own DH frame at q = 0, into a temporary JSON file;
# 2. make_meshes.py in headless Blender: models and exports the DAE files.
# With --preview, also renders the exported meshes posed at q = 0 into PNG
# (preview.py; further arguments go to it, e.g. --config ready --frames).
#
# Needs the project set-up (./run setup, or Debian's python3 with numpy and
# yaml) and Blender (Debian: apt-get install blender; BLENDER=... overrides).
# Neither the set-up nor the tests need Blender: the DAE files are committed.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd -P)"
HERE="$ROOT/tools/blender"
BLENDER="${BLENDER:-blender}"
if [[ -x "$ROOT/.ws/venv/bin/python" ]]; then PYTHON="$ROOT/.ws/venv/bin/python"; else PYTHON=/usr/bin/python3; fi

DH="$ROOT/config/lirl15_dh.yaml"
OUT="$ROOT/meshes"
PREVIEW=""
PREVIEW_ARGS=()
while (($#)); do
  case "$1" in
    --dh) DH="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --preview) PREVIEW="$2"; shift 2; PREVIEW_ARGS=("$@"); break ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "make_meshes.sh: unknown argument: $1" >&2; exit 2 ;;
  esac
done

command -v "$BLENDER" >/dev/null || { echo "make_meshes.sh: no '$BLENDER' (apt-get install blender)" >&2; exit 2; }

TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
GEOMETRY="$TMP/geometry.json"

PYTHONPATH="$ROOT/src${PYTHONPATH:+:$PYTHONPATH}" "$PYTHON" "$HERE/dh_geometry.py" "$DH" "$GEOMETRY"

# Blender prints a lot; keep its log, show ours, fail on a Python error.
run_blender() {
  local log="$TMP/blender.log"
  if ! "$BLENDER" -b --factory-startup --python-exit-code 1 --python "$@" >"$log" 2>&1; then
    cat "$log" >&2
    echo "make_meshes.sh: Blender failed" >&2
    exit 1
  fi
  grep -E '^(make_meshes|preview):' "$log" || true
}

run_blender "$HERE/make_meshes.py" -- --geometry "$GEOMETRY" --out "$OUT"
if [[ -n "$PREVIEW" ]]; then
  run_blender "$HERE/preview.py" -- --geometry "$GEOMETRY" --meshes "$OUT" --png "$PREVIEW" "${PREVIEW_ARGS[@]}"
fi
