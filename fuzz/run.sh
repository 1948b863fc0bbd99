#!/bin/sh
# fuzz/run.sh SECONDS — build the libFuzzer targets with the `fuzz` preset (clang, libFuzzer + ASan +
# UBSan) and run them for SECONDS in all (default 60), split between them: fuzz_network (the network
# reader and the derivation, seeded with networks/*.isd) and fuzz_compose (several virtual files
# through `use`, `slot` and `baseline`, seeded with fuzz/compose-seeds/ and networks/*.isd) a third
# each, fuzz_codegen (user text through the emitter: file, network and element names, force laws)
# and fuzz_checkpoint (checkpoint files, docs/scale-out.md) a sixth each.
# Crashes land in build-fuzz/artifacts/; turn each into a test (tests/synth/test_regressions.cpp for
# fuzz_network, tests/synth/test_compose.cpp for fuzz_compose, tests/codegen/test_user_text.cpp for
# fuzz_codegen, tests/cli/test_reliability_cli.cpp for fuzz_checkpoint).
set -eu
seconds=${1:-60}
network_seconds=$((seconds / 3))
compose_seconds=$((seconds / 3))
codegen_seconds=$(((seconds - network_seconds - compose_seconds) / 2))
checkpoint_seconds=$((seconds - network_seconds - compose_seconds - codegen_seconds))
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target fuzz_network fuzz_compose fuzz_codegen fuzz_checkpoint -j2
corpus=build-fuzz/corpus
codegen_corpus=build-fuzz/corpus-codegen
compose_corpus=build-fuzz/corpus-compose
checkpoint_corpus=build-fuzz/corpus-checkpoint
mkdir -p "$corpus" "$codegen_corpus" "$compose_corpus" "$checkpoint_corpus" build-fuzz/artifacts
cp networks/*.isd "$corpus"/
cp fuzz/compose-seeds/* networks/*.isd "$compose_corpus"/
# Seeds for fuzz_codegen: NUL-separated file name, network name, five names, a reason and a force law.
printf 'passive.isd\000passive\000x_body\000k1\000BA\000SWS\000det = 0\000k*x' >"$codegen_corpus/plain"
printf 'evil\n#include <cstdlib>\nint x = system("touch PWNED");\000a b\000*/\000??/\000\\\000"\000\r\000k*x^3 + tanh(x)' \
  >"$codegen_corpus/hostile"
# -timeout: one input must finish in 10 s (a hang is a bug too); -rss_limit_mb: no runaway expansion.
# No leak check: CLN keeps its number caches in never-freed statics, which LeakSanitizer reports at
# exit of every run; leaks of ours would still show up under the asan-ubsan test preset.
ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0}
# Seeds for fuzz_checkpoint: a whole checkpoint of the target's key, and one with a torn last line.
header='{"isd_checkpoint":1,"fingerprint":"0123456789abcdef","tasks":5,"noun":"points"}'
printf '%s\n{"task":0,"result":{"status":0,"rms":[1.5,"nan"],"share":0.25}}\n{"task":3,"result":{"status":2,"message":"x"}}\n' \
  "$header" >"$checkpoint_corpus/whole"
printf '%s\n{"task":1,"result":{"status":0,"rms":[2,3],"share":"inf"}}\n{"task":2,"res' "$header" \
  >"$checkpoint_corpus/torn"
export ASAN_OPTIONS
build-fuzz/fuzz/fuzz_network -dict=fuzz/network.dict -max_total_time="$network_seconds" -max_len=4096 -timeout=10 \
  -rss_limit_mb=2048 -detect_leaks=0 \
  -artifact_prefix=build-fuzz/artifacts/ -print_final_stats=1 "$corpus"
build-fuzz/fuzz/fuzz_compose -dict=fuzz/network.dict -max_total_time="$compose_seconds" -max_len=4096 -timeout=10 \
  -rss_limit_mb=2048 -detect_leaks=0 \
  -artifact_prefix=build-fuzz/artifacts/compose- -print_final_stats=1 "$compose_corpus"
build-fuzz/fuzz/fuzz_codegen -max_total_time="$codegen_seconds" -max_len=1024 -timeout=10 -rss_limit_mb=2048 \
  -detect_leaks=0 -artifact_prefix=build-fuzz/artifacts/codegen- -print_final_stats=1 "$codegen_corpus"
exec build-fuzz/fuzz/fuzz_checkpoint -max_total_time="$checkpoint_seconds" -max_len=4096 -timeout=10 \
  -rss_limit_mb=2048 -detect_leaks=0 -artifact_prefix=build-fuzz/artifacts/checkpoint- -print_final_stats=1 \
  "$checkpoint_corpus"
