#!/usr/bin/env bash
# The quick start's reproduce builds the program and nothing else (issue: a first result in minutes).
# Configures a scratch build tree with exactly the options `scripts/quickstart.sh targets reproduce`
# prints, asks make which commands building its targets would run (-n: nothing is compiled), and
# checks that they compile the CLI and the shipped models but no test, benchmark, fuzz program or
# Python module. Then the same for `test`: its build must contain the tests and the benchmarks.
set -euo pipefail
src="$1"; work="$2"
rm -rf "$work"; mkdir -p "$work"
trap 'rm -rf "$work"' EXIT

read_field() { sed -n "s/^$1: //p" <<<"$2"; }
dry_run() {  # dry_run NAME → the compile/link commands of that quick start's build, one a line
  local plan opts targets
  plan=$("$src/scripts/quickstart.sh" targets "$1")
  opts=$(read_field configure "$plan"); targets=$(read_field targets "$plan")
  # shellcheck disable=SC2086
  cmake -S "$src" -B "$work/$1" -G "Unix Makefiles" -DCMAKE_BUILD_TYPE=Release $opts >"$work/$1.configure.log" 2>&1 ||
    { cat "$work/$1.configure.log"; exit 1; }
  # shellcheck disable=SC2086
  make -C "$work/$1" -n -k $targets 2>/dev/null | grep -E -- '(-o |-c )' || true
}

fail=0
repro=$(dry_run reproduce)
for must in 'cli/src/main.cpp' 'generated/series_isd.cpp'; do
  grep -q -- "$must" <<<"$repro" || { echo "FAIL: the reproduce build does not compile $must"; fail=1; }
done
if grep -E -- '/tests/|/bench/|/fuzz/|/python/src/|gtest|benchmark' <<<"$repro" | head -5 | grep -q .; then
  echo "FAIL: the reproduce build compiles tests, benchmarks or the Python module:"
  grep -E -- '/tests/|/bench/|/fuzz/|/python/src/|gtest|benchmark' <<<"$repro" | head -5
  fail=1
fi
full=$(dry_run test)
for must in '/tests/sim/' '/bench/sim/'; do
  grep -q -- "$must" <<<"$full" || { echo "FAIL: the test build does not compile $must"; fail=1; }
done
n_repro=$(grep -c -- ' -c ' <<<"$repro" || true); n_full=$(grep -c -- ' -c ' <<<"$full" || true)
echo "reproduce compiles $n_repro translation units, test $n_full"
((fail == 0)) || exit 1
echo "quickstart targets: as documented"
