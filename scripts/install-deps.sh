#!/usr/bin/env bash
# Installs the Debian packages isd needs, only those that are missing. Safe to run repeatedly.
#   scripts/install-deps.sh --programs   what the `isd` program needs (the quick start's reproduce)
#   scripts/install-deps.sh              + the tests, benchmarks, CVODE, MPI and Python module
#   scripts/install-deps.sh --browser    + Chromium, for the report's browser tests
#   scripts/install-deps.sh --list …     print the package list of that set, install nothing
set -euo pipefail

# The programs: GiNaC, Eigen, Ceres, pagmo2, CLI11, nlohmann-json, OpenSSL's libcrypto (the cache's
# SHA-256) and gnuplot for the figures. 220 packages, 175 MB from an empty Debian 12 (2026-12-25).
programs=(cmake g++ make pkg-config
          libginac-dev libcln-dev libeigen3-dev libceres-dev libpagmo-dev libcli11-dev nlohmann-json3-dev
          libssl-dev gnuplot-nox)
# The rest: SUNDIALS (CVODE; Debian's libsundials-dev alone pulls PETSc, hypre, Open MPI and gfortran,
# 168 packages and 119 MB), the test and benchmark libraries, MPI and the Python module's packages.
# 471 packages, 396 MB in all.
everything=(python3 clang-format libsundials-dev libgtest-dev libgmock-dev libbenchmark-dev
            libopenmpi-dev openmpi-bin
            pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib python3-mpmath)

set_name=all
list_only=0
for a in "$@"; do
  case "$a" in
    --programs) set_name=programs ;;
    --browser) set_name=browser ;;
    --list) list_only=1 ;;
    *) echo "install-deps: unknown option '$a' (expected --programs, --browser or --list)" >&2; exit 2 ;;
  esac
done
packages=("${programs[@]}")
if [[ $set_name != programs ]]; then packages+=("${everything[@]}"); fi
if [[ $set_name == browser ]]; then packages+=(chromium); fi
if ((list_only)); then printf '%s\n' "${packages[@]}"; exit 0; fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present" >&2
  exit 0
fi

sudo=()
if [[ $(id -u) -ne 0 ]]; then sudo=(sudo); fi
echo "install-deps: installing ${missing[*]}" >&2
"${sudo[@]}" apt-get update -q >&2
DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}" >&2
