#!/usr/bin/env bash
# The README's Quick start. From a fresh clone on Debian 12:
#   scripts/quickstart.sh reproduce [isd reproduce options…]   install, build `isd`, run the whole paper
#   scripts/quickstart.sh test                                 install, build everything, run every test
#   scripts/quickstart.sh targets reproduce|test               print what that command builds, do nothing
# reproduce installs only what the program needs (scripts/install-deps.sh --programs) and builds only
# the `isd` target (the shipped models are part of it), so a first result comes without the tests,
# benchmarks, CVODE, MPI or the Python module; test installs and builds all of it in the same build/.
# Both link the program as ~/.local/bin/isd (a symlink, made only where none or our own is) and say so.
set -euo pipefail
cd "$(dirname "$0")/.."
what="${1:-}"; shift || true

# ISD_PRESET picks the CMake configure preset (default `default`, into build/); CI sets `ci`
# (warnings are errors, into build-ci/).
preset="${ISD_PRESET:-default}"
case "$preset" in
  default) dir=build ;;
  ci)      dir=build-ci ;;
  *) echo "quickstart: ISD_PRESET must be default or ci, not '$preset'" >&2; exit 2 ;;
esac

# What each command configures and builds: the options it sets and the targets (empty = all).
configure_options() {
  case "$1" in
    reproduce) echo "-DISD_BUILD_TESTS=OFF -DISD_BUILD_BENCH=OFF" ;;
    test)      echo "-DISD_BUILD_TESTS=ON -DISD_BUILD_BENCH=ON" ;;
  esac
}
build_targets() {
  case "$1" in
    reproduce) echo "isd" ;;
    test)      echo "" ;;
  esac
}

case "$what" in
  targets)
    which="${1:-}"
    case "$which" in
      reproduce|test) echo "configure: $(configure_options "$which")"; echo "targets: $(build_targets "$which")"; exit 0 ;;
      *) echo "usage: scripts/quickstart.sh targets reproduce|test" >&2; exit 2 ;;
    esac ;;
  reproduce) scripts/install-deps.sh --programs ;;
  test)      scripts/install-deps.sh --browser ;;
  *) echo "usage: scripts/quickstart.sh reproduce|test [args…]" >&2; exit 2 ;;
esac

jobs=$(nproc 2>/dev/null || echo 2)
# A build tree that a reproduce run configured before the test packages were installed has their
# absence cached (SUNDIALS, MPI, pybind11): configure it afresh once when the set grows.
fresh=()
if [[ $what == test && -f $dir/CMakeCache.txt ]] && grep -q '^ISD_BUILD_TESTS:BOOL=OFF' "$dir/CMakeCache.txt"; then
  fresh=(--fresh)
fi
# shellcheck disable=SC2046 # the options are words
cmake "${fresh[@]}" --preset "$preset" $(configure_options "$what") >&2
targets=$(build_targets "$what")
if [[ -n $targets ]]; then
  # shellcheck disable=SC2086
  cmake --build --preset "$preset" -j "$jobs" --target $targets >&2
else
  cmake --build --preset "$preset" -j "$jobs" >&2
fi

# isd on PATH: ~/.local/bin/isd → this build's program. Never replace a file or a foreign link.
link_isd() {
  local bin="${HOME:-}/.local/bin" target
  target="$(pwd)/$dir/cli/isd"
  if [[ -z ${HOME:-} ]]; then
    echo "quickstart: no HOME, so no ~/.local/bin/isd; the program is $target" >&2; return 0
  fi
  if [[ -e $bin/isd || -L $bin/isd ]]; then
    if [[ -L $bin/isd && "$(readlink "$bin/isd")" == */cli/isd ]]; then
      ln -sfn "$target" "$bin/isd"
    else
      echo "quickstart: $bin/isd exists and is not a link to an isd build; left as it is. The program is $target" >&2
      return 0
    fi
  else
    mkdir -p "$bin" && ln -s "$target" "$bin/isd"
  fi
  case ":$PATH:" in
    *":$bin:"*) echo "quickstart: isd is on PATH ($bin/isd → $target)" >&2 ;;
    *) echo "quickstart: linked $bin/isd → $target; put it on PATH with: export PATH=\"$bin:\$PATH\"" >&2 ;;
  esac
}
link_isd

case "$what" in
  reproduce) exec "./$dir/cli/isd" reproduce "$@" ;;
  test)      exec ctest --test-dir "$dir" --output-on-failure -j "$jobs" "$@" ;;
esac
