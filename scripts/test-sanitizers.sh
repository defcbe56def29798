#!/usr/bin/env bash
# One instrumented build (clang, AddressSanitizer + UndefinedBehaviorSanitizer, and libFuzzer's
# coverage) in build-sanitize/, serving two checks:
#   - the whole test suite under the sanitizers: any invalid access, leak or undefined
#     behaviour fails the test it happens in;
#   - the fuzz targets of fuzz/, each for PROPRIO_FUZZ_SECONDS (20) from its seed corpus.
# UBSan skips Eigen's templates (scripts/ubsan-ignore.txt says why); ASan covers them.
# Called by scripts/test.sh after the plain build's tests; PROPRIO_SANITIZE=0 there skips it.
# The Python module is not built here: an instrumented extension would need the sanitizer
# runtime preloaded into the interpreter; the plain build runs its tests.
# Extra arguments go to ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
flags="-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer"
flags+=" -fno-sanitize-recover=undefined -fno-sanitize=vptr -g1"
flags+=" -fsanitize-ignorelist=$PWD/scripts/ubsan-ignore.txt"
# C (the ROS 2 node's idlc-generated types) with clang too: gcc's implicit link libraries would
# bring its own ASan runtime beside clang's.
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_C_COMPILER=clang -DCMAKE_C_FLAGS="$flags" \
  -DPROPRIO_BUILD_BENCHMARKS=OFF -DPROPRIO_BUILD_FUZZERS=ON -DPROPRIO_BUILD_PYTHON=OFF \
  -DPROPRIO_FUZZ_SECONDS="${PROPRIO_FUZZ_SECONDS:-20}" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" >&2
cmake --build build-sanitize -j"$(nproc)" >&2
export ASAN_OPTIONS="detect_leaks=1:check_initialization_order=1"
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The soak streams 10 minutes here (an hour in the plain build), and the bag corruption sweep
# takes every 4th byte (every byte in the plain build).
export PROPRIO_SOAK_MINUTES=10
export PROPRIO_BAG_SWEEP_STEP=4
# Left out here: the formatting check; the three node tests whose criterion is keeping up with a
# 1 kHz stream in real time, which an instrumented node (3-10x slower) need not do (the other
# node tests run the node under the sanitizers); and the install test, whose outside project is
# built without the sanitizer runtime the installed libraries need. The plain build runs them.
ctest --test-dir build-sanitize --output-on-failure -j"$(nproc)" \
  -E "^Style\.|^Install\.|^RosNode\.(EventsMatchTheLibraryAndTheTruth|SurvivesWhatRealSystemsDoToAStream)$|^Ros2Node\.EventsMatchTheLibraryOverDds$" "$@"
