#!/usr/bin/env bash
# Every subcommand's --help ends with an "Examples:" section (docs/commands.md),
# and every example in it runs: each subcommand's examples in order, in a fresh
# directory, exit code 0 ("sudo" lines are for the robot and are only listed).
# $1 = path to the balancebot binary.
set -euo pipefail
BIN=$(realpath "${1:-build/balancebot}")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# The subcommands, from the top-level help.
mapfile -t subs < <("$BIN" --help | awk '/^SUBCOMMANDS:|^Subcommands:/ {on = 1; next} on && /^  [a-z]/ {print $1}')
(( ${#subs[@]} >= 13 )) || fail "found ${#subs[@]} subcommands in balancebot --help"

balancebot() { "$BIN" "$@"; }
export -f balancebot
export BIN
ran=0
for sub in "${subs[@]}"; do
  "$BIN" "$sub" --help > "$T/$sub.help" || fail "$sub --help exited non-zero"
  # The section is last: nothing but examples after the "Examples:" line.
  awk '/^Examples:$/ {on = 1; next} on' "$T/$sub.help" > "$T/$sub.examples"
  grep -q '^Examples:$' "$T/$sub.help" || fail "$sub --help has no Examples section"
  n=$(grep -cE '^  (sudo )?balancebot ' "$T/$sub.examples" || true)
  (( n >= 1 )) || fail "$sub --help: no example lines"
  grep -vE '^  (sudo )?balancebot |^$' "$T/$sub.examples" && fail "$sub --help: text after the examples"
  grep -qE "^  (sudo )?balancebot .*\\b$sub\\b" "$T/$sub.examples" || fail "$sub --help: no example runs $sub"
  mkdir "$T/run-$sub"
  while IFS= read -r line; do
    cmd=${line#  }
    [[ $cmd == sudo* ]] && continue
    (cd "$T/run-$sub" && bash -c "set -eo pipefail; $cmd" > "$T/out" 2> "$T/err") ||
      { cat "$T/err" >&2; fail "$sub --help example failed: $cmd"; }
    ran=$((ran + 1))
  done < <(grep -E '^  (sudo )?balancebot ' "$T/$sub.examples")
done
(( ran >= 20 )) || fail "ran only $ran examples"
echo "help_examples_test: ${#subs[@]} subcommands, $ran examples run"
