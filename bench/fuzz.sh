#!/usr/bin/env bash
# The long fuzzing run (CI fuzzes the same target for 60 s): SECONDS, default an hour.
#   bash bench/fuzz.sh [SECONDS]
set -euo pipefail
exec bash "$(dirname "$0")/../scripts/fuzz.sh" "${1:-3600}"
