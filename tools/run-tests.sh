#!/usr/bin/env bash
# Set up (idempotent, cached) and run the DEMSPH test suite.  Extra arguments go to pytest.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$here/tools/setup.sh"
# shellcheck disable=SC1091
source "$here/build/env.sh"
cd "$here"
exec python -m pytest -ra tests "$@"
