#!/usr/bin/env bash
# The README's Quick start. From a fresh clone on Debian 12:
#   scripts/quickstart.sh reproduce [isd reproduce options…]   install, build, run the whole paper
#   scripts/quickstart.sh test                                 install, build, run every test
set -euo pipefail
cd "$(dirname "$0")/.."
what="${1:-}"; shift || true
case "$what" in
  reproduce) scripts/install-deps.sh ;;
  test)      scripts/install-deps.sh --browser ;;
  *) echo "usage: scripts/quickstart.sh reproduce|test [args…]" >&2; exit 2 ;;
esac

# ISD_PRESET picks the CMake configure preset (default `default`, into build/); CI sets `ci`
# (warnings are errors, into build-ci/).
preset="${ISD_PRESET:-default}"
case "$preset" in
  default) dir=build ;;
  ci)      dir=build-ci ;;
  *) echo "quickstart: ISD_PRESET must be default or ci, not '$preset'" >&2; exit 2 ;;
esac
jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset "$preset" >&2
cmake --build --preset "$preset" -j "$jobs" >&2

case "$what" in
  reproduce) exec "./$dir/cli/isd" reproduce "$@" ;;
  test)      exec ctest --test-dir "$dir" --output-on-failure -j "$jobs" "$@" ;;
esac
