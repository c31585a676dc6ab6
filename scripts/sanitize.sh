#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build (docs/testing.md): builds
# the program, the unit tests and the benchmarks (bench.each_runs runs each
# once) into build-asan/ with clang (-DBB_SANITIZE=ON,
# -O2 -g, cmake/sanitizers.cmake), then runs the unit tests (balancebot_tests)
# and the command-line tests (tests/*_test.sh) with every sanitizer report
# fatal: a report, a leak or a failed test makes this script exit non-zero.
# The tree is configured with -DBB_FUZZ=ON too, so scripts/fuzz.sh builds the
# fuzz targets in it over the same instrumented library instead of compiling
# the library a second time.
#
#   bash scripts/sanitize.sh            build and run everything below
#   bash scripts/sanitize.sh --build    build only
#
# Skipped in this build: tests/report_browser_test.sh (headless Chromium on the
# reports; it exercises the web page, not the C++ code, and the sanitized
# program only makes its input files) and the slow tests (ctest label slow: the
# Debian package, which is built from the Release build and would otherwise
# compile its Python module and man pages here a second time, under the
# sanitizers). Set BB_SANITIZE_SKIP to a ctest regular expression to skip other
# tests, or to '' to skip none of those.
set -euo pipefail
cd "$(dirname "$0")/.."
export CCACHE_BASEDIR="$PWD"
# The build has debug info (-g), for which ccache by default also hashes the
# working directory: every clone would compile from cold. The compiler cache
# is shared across clones instead (the debug info's compilation directory is
# then that of the clone that first compiled the file; the paths in it are
# relative to the tree, CCACHE_BASEDIR).
export CCACHE_NOHASHDIR=true
BUILD=build-asan
JOBS=$(nproc)

start=$SECONDS
command -v clang++ >/dev/null || { echo "sanitize.sh: clang++ is missing: run scripts/install-deps.sh" >&2; exit 1; }
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_COMPILER=clang++ -DBB_SANITIZE=ON -DBB_FUZZ=ON >/dev/null
cmake --build "$BUILD" -j"$JOBS" --target balancebot_tests balancebot balancebot_bench
echo "sanitize: built $BUILD/ in $((SECONDS - start)) s"
[[ ${1:-} == --build ]] && exit 0

# Every report is fatal (the code is also built with -fno-sanitize-recover=all);
# exit code 86 marks a sanitizer's own exit, distinct from a test's failure.
export ASAN_OPTIONS="halt_on_error=1:exitcode=86:detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:strict_string_checks=1:print_summary=1"
export UBSAN_OPTIONS="halt_on_error=1:exitcode=86:print_stacktrace=1:report_error_type=1"
export LSAN_OPTIONS="exitcode=86"

skip=${BB_SANITIZE_SKIP-script\.report_browser_test}
start=$SECONDS
# CPU slots as in scripts/test.sh: the tests that wait on the wall clock run beside the others.
ctest --test-dir "$BUILD" --output-on-failure -j"$((2 * JOBS))" --resource-spec-file "$PWD/$BUILD/ctest-resources.json" \
  --timeout 1500 -LE slow ${skip:+-E "$skip"}
echo "sanitize: tests passed under ASan+UBSan in $((SECONDS - start)) s (skipped: label slow${skip:+, $skip})"
