#!/usr/bin/env bash
# One command: install what is missing, build, run every test; then the
# AddressSanitizer + UndefinedBehaviorSanitizer build runs the unit and
# command-line tests again (scripts/sanitize.sh, build-asan/) and every fuzz
# target runs for a bounded time from its seed corpus (scripts/fuzz.sh), any
# report failing the run (docs/testing.md).
#
#   BB_FUZZ_TIME=S      seconds per fuzz target (default 10)
#   BB_TEST_SANITIZE=0  skip the sanitizer build and the fuzz targets (they add
#                       several minutes on two cores; default 1, as in .ci/run)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
# Two CPU slots per core (build/ctest-resources.json, CMakeLists.txt): a busy
# test holds two; a half of the report's browser test, or a test that mostly
# waits on the wall clock, one; at most 2 x cores tests at a time.
start=$SECONDS
ctest --test-dir build --output-on-failure -j"$((2 * $(nproc)))" --resource-spec-file "$PWD/build/ctest-resources.json"
echo "test: the suite took $((SECONDS - start)) s"
if [[ ${BB_TEST_SANITIZE:-1} == 0 ]]; then
  echo "test: sanitizer build and fuzz targets not run (BB_TEST_SANITIZE=0)"
  exit 0
fi
start=$SECONDS
bash scripts/sanitize.sh
bash scripts/fuzz.sh --time "${BB_FUZZ_TIME:-10}"
echo "test: sanitizer build, its tests and the fuzz targets took $((SECONDS - start)) s"
