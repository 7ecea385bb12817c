#!/usr/bin/env bash
# The test suite: set-up (idempotent), then pytest over test/. Extra arguments go to pytest.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
scripts/setup.sh --quiet
source scripts/env.sh
exec .venv/bin/python -m pytest "$@"
