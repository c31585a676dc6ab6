#!/usr/bin/env bash
# The unity build's names: tools/check_unity_names.py finds no name kept to
# one file that a unity batch could resolve to another's. Then it must refuse
# what it is for, on a copy of the tree: a test helper that hides a header's
# (the plant tests' driven(left, right) against test_plant_inputs.hpp's
# driven(duty, volts), which failed the plant's tests only in the unity build),
# and one helper name kept in two files of one library.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 tools/check_unity_names.py
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/tools" "$tmp/src"
cp tools/check_unity_names.py "$tmp/tools/"
cp -r src/balancebot "$tmp/src/"
cp -r apps "$tmp/"
python3 "$tmp/tools/check_unity_names.py" >/dev/null
cat >> "$tmp/src/balancebot/sim/plant_rotor_test.cpp" <<'CPP'
namespace bb {
namespace {
DriveInput driven(double left, double right) { return driven_sides(left, right); }
}  // namespace
}  // namespace bb
CPP
if out=$(python3 "$tmp/tools/check_unity_names.py" 2>&1); then
  echo "FAIL: a test's driven() hiding the header's passed"; exit 1
fi
grep -q "bb_sim_tests: 'driven' kept to its file (.*plant_rotor_test.cpp:[0-9]*) hides the header's (.*test_plant_inputs.hpp:[0-9]*)" <<<"$out" || {
  echo "FAIL: the message does not name the target, the name and both places:"; echo "$out"; exit 1; }
cp src/balancebot/sim/plant_rotor_test.cpp "$tmp/src/balancebot/sim/"
printf 'namespace bb {\nnamespace {\nint hex_text(int v) { return v; }\n}  // namespace\n}  // namespace bb\n' >> "$tmp/src/balancebot/robot/mpu.cpp"
if out=$(python3 "$tmp/tools/check_unity_names.py" 2>&1); then
  echo "FAIL: hex_text kept in two files of bb_robot passed"; exit 1
fi
grep -q "bb_robot: 'hex_text' is kept to its file in more than one file: .*hw_check.cpp:[0-9]*, .*mpu.cpp:[0-9]*" <<<"$out" || {
  echo "FAIL: the message does not name both files:"; echo "$out"; exit 1; }
echo "unity names: clean; a hidden header name and a name kept in two files are refused"
