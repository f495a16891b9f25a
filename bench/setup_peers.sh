#!/usr/bin/env bash
# The peers bench/fk_bench.py measures dq_fk against, from PyPI, in a venv of
# their own (.ws/peers): they need a numpy newer than Debian's, which the ROS
# python must not see. About 900 MB.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd -P)"
/usr/bin/python3 -m venv "$ROOT/.ws/peers"
"$ROOT/.ws/peers/bin/python" -m pip install --disable-pip-version-check -q \
  pin dqrobotics roboticstoolbox-python
echo "peers ready in .ws/peers; now: .ws/venv/bin/python bench/fk_bench.py"
