#!/bin/sh
# fuzz/run.sh SECONDS — build fuzz_network with the `fuzz` preset (clang, libFuzzer + ASan + UBSan)
# and fuzz the network reader and the derivation for SECONDS (default 60), seeded with networks/*.isd.
# Crashes land in build-fuzz/artifacts/; turn each into a test in tests/synth/test_regressions.cpp.
set -eu
seconds=${1:-60}
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target fuzz_network -j2
corpus=build-fuzz/corpus
mkdir -p "$corpus" build-fuzz/artifacts
cp networks/*.isd "$corpus"/
# -timeout: one input must finish in 10 s (a hang is a bug too); -rss_limit_mb: no runaway expansion.
# No leak check: CLN keeps its number caches in never-freed statics, which LeakSanitizer reports at
# exit of every run; leaks of ours would still show up under the asan-ubsan test preset.
ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0}
export ASAN_OPTIONS
exec build-fuzz/fuzz/fuzz_network -dict=fuzz/network.dict -max_total_time="$seconds" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
  -detect_leaks=0 \
  -artifact_prefix=build-fuzz/artifacts/ -print_final_stats=1 "$corpus"
