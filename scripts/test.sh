#!/usr/bin/env bash
# One command: install what is missing, build, run every test.
#
#   bash scripts/test.sh          the Release build and the suite but its slow tests
#   bash scripts/test.sh --full   that with the slow tests (ctest label slow:
#                                 the Debian package, tests/package_test.sh),
#                                 then the AddressSanitizer +
#                                 UndefinedBehaviorSanitizer build runs the unit
#                                 and command-line tests again
#                                 (scripts/sanitize.sh, build-asan/) and every
#                                 fuzz target runs for a bounded time from its
#                                 seed corpus (scripts/fuzz.sh), any report
#                                 failing the run (docs/testing.md); .ci/run
#                                 runs this
#   BB_FUZZ_TIME=S                with --full: seconds per fuzz target (default 10)
set -euo pipefail
cd "$(dirname "$0")/.."
full=0
for a in "$@"; do
  case $a in
    --full) full=1 ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "test.sh: unknown argument '$a' (--full, --help)" >&2; exit 2 ;;
  esac
done
bash scripts/install-deps.sh
bash scripts/build.sh
# Two CPU slots per core (build/ctest-resources.json, CMakeLists.txt): a busy
# test holds two; a half of the report's browser test, or a test that mostly
# waits on the wall clock, one; at most 2 x cores tests at a time.
start=$SECONDS
# The slow tests (ctest label slow: the Debian package's build and check)
# run only with --full.
slow=(-LE slow)
((full)) && slow=()
ctest --test-dir build --output-on-failure -j"$((2 * $(nproc)))" --resource-spec-file "$PWD/build/ctest-resources.json" "${slow[@]}"
echo "test: the suite took $((SECONDS - start)) s"
if ((!full)); then
  echo "test: slow tests (label slow), sanitizer build and fuzz targets not run (bash scripts/test.sh --full runs them)"
  exit 0
fi
start=$SECONDS
bash scripts/sanitize.sh
bash scripts/fuzz.sh --time "${BB_FUZZ_TIME:-10}"
echo "test: sanitizer build, its tests and the fuzz targets took $((SECONDS - start)) s"
