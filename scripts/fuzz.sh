#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/*_fuzz.cpp; clang, -fsanitize=fuzzer,
# address,undefined) into build-asan/fuzz/ (the tree of scripts/sanitize.sh,
# whose instrumented library they link) and runs each for a bounded time or a
# bounded number of inputs, starting from its committed seed corpus
# fuzz/corpus/NAME/ (docs/testing.md).
#
#   bash scripts/fuzz.sh                    every target for 20 s
#   bash scripts/fuzz.sh --time 60          every target for 60 s
#   bash scripts/fuzz.sh --runs 1000000     every target for 10^6 inputs
#   bash scripts/fuzz.sh --runs N --time S  N inputs, but at most S seconds, each
#   bash scripts/fuzz.sh --build            build only
#   bash scripts/fuzz.sh [options] config set   only the targets named (NAME of NAME_fuzz)
#   --jobs J                                targets run J at a time (default: nproc)
#
# Any crash, sanitizer report, leak, input slower than 10 s (a hang) or
# out-of-memory fails the run: libFuzzer saves the input as
# out/fuzz/NAME/crash-* (or timeout-*, oom-*, leak-*), the log is
# out/fuzz/NAME/fuzz.log, and this script exits 1. Inputs that grew coverage
# go to out/fuzz/corpus/NAME/ (git-ignored; the seed corpus is only read).
# A table of inputs, time, coverage (libFuzzer's cov: edges, ft: features)
# and findings per target ends the output and is kept in out/fuzz/summary.md.
# Replay a saved input: build-asan/fuzz/NAME_fuzz FILE.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
export CCACHE_BASEDIR="$ROOT"
# The build has debug info (-g), for which ccache by default also hashes the
# working directory: every clone would compile from cold. The compiler cache
# is shared across clones instead (the debug info's compilation directory is
# then that of the clone that first compiled the file; the paths in it are
# relative to the tree, CCACHE_BASEDIR).
export CCACHE_NOHASHDIR=true
BUILD=build-asan
OUT=out/fuzz
time_s=20
time_given=0
runs=""
jobs=$(nproc)
build_only=0
targets=()
while (($#)); do
  case $1 in
    --time) time_s=$2; time_given=1; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --build) build_only=1; shift ;;
    -h|--help) sed -n '2,23p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[[ $time_s =~ ^[0-9]+$ && $time_s -gt 0 ]] || { echo "fuzz.sh: --time must be a whole number of seconds > 0" >&2; exit 2; }
[[ -z $runs || $runs =~ ^[0-9]+$ && $runs -gt 0 ]] || { echo "fuzz.sh: --runs must be a whole number > 0" >&2; exit 2; }
[[ $jobs =~ ^[0-9]+$ && $jobs -gt 0 ]] || { echo "fuzz.sh: --jobs must be a whole number > 0" >&2; exit 2; }
command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ is missing: run scripts/install-deps.sh" >&2; exit 1; }

start=$SECONDS
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_COMPILER=clang++ -DBB_SANITIZE=ON -DBB_FUZZ=ON >/dev/null
cmake --build "$BUILD" -j"$(nproc)" --target fuzzers
echo "fuzz: built $BUILD/fuzz/ in $((SECONDS - start)) s"
((build_only)) && exit 0

if ((${#targets[@]} == 0)); then
  for f in fuzz/*_fuzz.cpp; do n=$(basename "$f" .cpp); targets+=("${n%_fuzz}"); done
fi
for t in "${targets[@]}"; do
  [[ -x $BUILD/fuzz/${t}_fuzz ]] || { echo "fuzz.sh: no target $t (fuzz/${t}_fuzz.cpp)" >&2; exit 2; }
done

# libFuzzer stops at the first finding; every sanitizer report is fatal.
# Tuned for inputs per second, not for the detail of a report (replay a saved
# input with the defaults for that): no detect_stack_use_after_return (on in
# scripts/sanitize.sh; it halves the rate), allocation stacks 2 frames deep,
# no fill of new memory, a smaller quarantine (together 1.6x the rate of the
# configuration loader, whose YAML parser allocates a lot).
export ASAN_OPTIONS="detect_leaks=1:check_initialization_order=1:strict_init_order=1:malloc_context_size=2:max_malloc_fill_size=0:quarantine_size_mb=32"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:report_error_type=1"

run_one() {  # NAME -> out/fuzz/NAME/{fuzz.log,result}
  local t=$1 dir="$OUT/$1" limit
  rm -rf "$dir" && mkdir -p "$dir" "$OUT/corpus/$t"
  if [[ -z $runs ]]; then limit=(-max_total_time="$time_s")
  elif ((time_given)); then limit=(-runs="$runs" -max_total_time="$time_s")
  else limit=(-runs="$runs"); fi
  local seeds=() max_len=8192 biggest
  if [[ -d fuzz/corpus/$t ]]; then
    seeds=("fuzz/corpus/$t")
    biggest=$(find "fuzz/corpus/$t" -type f -printf '%s\n' | sort -n | tail -1)
    ((${biggest:-0} > max_len)) && max_len=$biggest
  fi
  local t0=$SECONDS rc=0
  "$BUILD/fuzz/${t}_fuzz" "${limit[@]}" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$dir/" "$OUT/corpus/$t" "${seeds[@]}" >"$dir/fuzz.log" 2>&1 || rc=$?
  local secs=$((SECONDS - t0))
  local units; units=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/fuzz.log" | tail -1)
  local findings; findings=$(find "$dir" -maxdepth 1 \( -name 'crash-*' -o -name 'timeout-*' -o -name 'oom-*' -o -name 'leak-*' \) | wc -l)
  # Coverage at the end: libFuzzer's last status line, "#N DONE cov: C ft: F ...".
  local cov ft
  cov=$(grep -o 'cov: [0-9]*' "$dir/fuzz.log" | tail -1 | cut -d' ' -f2)
  ft=$(grep -o 'ft: [0-9]*' "$dir/fuzz.log" | tail -1 | cut -d' ' -f2)
  echo "$t ${units:-0} $secs $findings $rc ${cov:-0} ${ft:-0}" >"$dir/result"
}

start=$SECONDS
pending=("${targets[@]}")
running=0
for t in "${pending[@]}"; do
  run_one "$t" &
  running=$((running + 1))
  if ((running >= jobs)); then wait -n || true; running=$((running - 1)); fi
done
wait || true
total=$((SECONDS - start))

failed=0
{
  echo "| target | inputs | time (s) | inputs/s | cov | ft | findings | result |"
  echo "|---|---:|---:|---:|---:|---:|---:|---|"
  for t in "${targets[@]}"; do
    read -r name units secs findings rc cov ft <"$OUT/$t/result"
    rate=$((secs > 0 ? units / secs : units))
    if [[ $rc -eq 0 && $findings -eq 0 ]]; then res=ok; else res="FAILED (exit $rc; see $OUT/$t/fuzz.log)"; failed=1; fi
    echo "| $name | $units | $secs | $rate | $cov | $ft | $findings | $res |"
  done
} | tee "$OUT/summary.md"
if [[ -z $runs ]]; then each="$time_s s"; elif ((time_given)); then each="$runs inputs or $time_s s"; else each="$runs inputs"; fi
echo "fuzz: ${#targets[@]} targets in $total s ($each each, $jobs at a time)"
if ((failed)); then
  for t in "${targets[@]}"; do
    read -r _ _ _ findings rc _ <"$OUT/$t/result"
    if [[ $rc -ne 0 || $findings -ne 0 ]]; then echo "--- $t: end of $OUT/$t/fuzz.log"; tail -40 "$OUT/$t/fuzz.log"; fi
  done
  exit 1
fi
