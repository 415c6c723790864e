#!/usr/bin/env bash
# Builds the checkpoint fuzzer with clang's libFuzzer, ASan and UBSan in build-fuzz/ and runs
# it for the given number of seconds (default 600) on a seed corpus of real checkpoints.
# Findings (crashes, leaks, timeouts) land in build-fuzz/ as crash-*, timeout-* files.
set -euo pipefail
cd "$(dirname "$0")/../.."
secs=${1:-600}
cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DMESOLITH_FUZZ=ON -DMESOLITH_SANITIZE=ON \
  -DMESOLITH_TESTS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPython3_EXECUTABLE=/usr/bin/python3 >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target fuzz_checkpoint seed_corpus
mkdir -p build-fuzz/corpus
build-fuzz/seed_corpus build-fuzz/corpus
cd build-fuzz
ASAN_OPTIONS=detect_leaks=1 ./fuzz_checkpoint corpus -max_total_time="$secs" -timeout=10 -rss_limit_mb=4096 \
  -max_len=200000 -print_final_stats=1
