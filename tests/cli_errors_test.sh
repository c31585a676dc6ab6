#!/usr/bin/env bash
# Command-line errors: every one starts with "balancebot:", exits with code 2,
# and a misspelt subcommand, option, scenario, mission or fault kind gets a
# suggestion (docs/commands.md). $1 = path to the balancebot binary.
set -euo pipefail
BIN=${1:-build/balancebot}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

expect() {  # expect EXPECTED_FIRST_LINE ARGS...
  local want=$1; shift
  set +e
  "$BIN" "$@" > "$T/out" 2> "$T/err"; local rc=$?
  set -e
  [[ $rc -eq 2 ]] || { cat "$T/err"; fail "balancebot $*: exit $rc, expected 2"; }
  [[ $(head -1 "$T/err") == "$want" ]] || fail "balancebot $*: first line '$(head -1 "$T/err")', expected '$want'"
  [[ ! -s $T/out ]] || fail "balancebot $*: printed to stdout"
}
expect "balancebot: unknown command 'desgin'; did you mean 'design'?" desgin
expect "balancebot: unknown command 'xyzzy'" xyzzy
expect "balancebot: sim: unknown option --duraton; did you mean '--duration'?" sim --duraton 3
expect "balancebot: sim: unknown option --frobnicate" sim --frobnicate
expect "balancebot: sim: --duration: 1 required FLOAT missing" sim --duration
expect "balancebot: design: unknown option --jsn; did you mean '--json'?" design --jsn
grep -q "^Run 'balancebot design --help' for the options.$" "$T/err" || fail "no pointer to --help"
expect "balancebot: A subcommand is required" 
"$BIN" sim --scenario blance --out "$T/x" 2> "$T/err" && fail "unknown scenario accepted"
grep -q "unknown scenario; did you mean 'balance'?" "$T/err" || { cat "$T/err"; fail "scenario suggestion"; }
"$BIN" sim --scenario balance --fault imu-stak@1 --out "$T/x" 2> "$T/err" && fail "unknown fault accepted"
grep -q "unknown fault kind 'imu-stak'; did you mean 'imu-stuck'?" "$T/err" || { cat "$T/err"; fail "fault suggestion"; }
"$BIN" run --board pil --mission sqare --out "$T/x" 2> "$T/err" && fail "unknown mission accepted"
grep -q "got 'sqare'; did you mean 'square'?" "$T/err" || { cat "$T/err"; fail "mission suggestion"; }
# Help and version are not errors.
"$BIN" --version > /dev/null || fail "--version"
"$BIN" sim --help > /dev/null || fail "sim --help"
echo "cli_errors_test: ok"
