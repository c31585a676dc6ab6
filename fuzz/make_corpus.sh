#!/usr/bin/env bash
# Regenerates the seed corpora fuzz/corpus/NAME/ of the fuzz targets from the
# project's own files (config/seed.yaml, examples/rc_drive.csv) and from short
# runs of the program, kept small (each file < 10 kB). The corpus is committed;
# run this again after a file format changes, then commit the result.
#   bash fuzz/make_corpus.sh [BIN]     BIN: the balancebot program (default build/balancebot)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/balancebot}
[[ -x $BIN ]] || { echo "make_corpus.sh: $BIN is missing: build it first (scripts/build.sh)" >&2; exit 1; }
C=fuzz/corpus
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
# Only the corpora made here are renewed (fuzz/corpus/dsm/ and others are kept).
mkdir -p "$C"/{config,set,fault,motor_log,gyro_trace,telemetry,rc_script,waypoints,live,board,rc_calibration,mcap}
find "$C"/{config,set,fault,motor_log,gyro_trace,telemetry,rc_script,waypoints,live,board,rc_calibration,mcap} -type f ! -name 'overflow_*' -delete

# keep N FILE: the header and about N rows spread evenly over FILE.
keep() { awk -v n="$1" 'NR == FNR { rows++; next } FNR == 1 { print; step = rows / n; if (step < 1) step = 1; next }
                         (FNR - 2) % int(step) == 0 { print }' "$2" "$2"; }

# config: the seed robot without its comments, and a few variants of it.
grep -v '^ *#' config/seed.yaml | sed 's/ *#.*$//' >"$C/config/seed.yaml"
sed 's/^\(  controller:\).*/\1 lqr/' "$C/config/seed.yaml" >"$C/config/seed_lqr.yaml"
awk '/^[a-z]/ { keep = ($1 == "robot:" || $1 == "motors:" || $1 == "control:") } keep' "$C/config/seed.yaml" >"$C/config/required_sections.yaml"
printf 'robot:\n  wheel_radius_m: [0.04]\n' >"$C/config/bad_type.yaml"

# set: one override per line, keys and values as in the seed robot.
printf 'control.controller=lqr\n' >"$C/set/controller"
printf 'control.lqr.q=[50, 10, 1000, 0.1]\ncontrol.lqr.r=500\n' >"$C/set/lqr_weights"
printf 'robot.wheel_radius_m=0.04025\nrobot.baseline_m=0.206\nmotors.left.resistance_ohm=6.1\n' >"$C/set/geometry"
printf 'sim.imu.gyro_noise_density_radps_rthz=0.001\nsim.battery.voltage_v=11.1\n' >"$C/set/sim"
printf 'motors.left.encoder_polarity=-1\nbench.motor.levels=3\n' >"$C/set/integers"

# fault: every kind with its value, as in sim/faults.hpp.
for spec in push@1::0.2 imu-dropout@2:0.5 imu-nan@1:0.1 imu-stuck@1 enc-left-stuck@0.5:1 enc-right-stuck@0.5 \
            enc-left-jump@1::100 enc-right-jump@1:0:-37 motor-left-fail@3 motor-right-fail@3:1 \
            motor-left-weak@1:0:0.5 motor-right-weak@1:2:0.25 battery-sag@0.6:0.05:1.5 rc-loss@8; do
  printf '%s' "$spec" >"$C/fault/${spec%%@*}"
done

# motor_log: a short simulated bench run (1 level per direction), thinned out.
"$BIN" sim --scenario motor-test --out "$TMP/motor" --plant-set bench.motor.levels=1 --plant-set bench.motor.hold_s=2.5 \
  --plant-set bench.motor.rest_s=0.3 --plant-set bench.motor.sample_period_s=0.02 >/dev/null
keep 250 "$TMP/motor/motor_left.csv" >"$C/motor_log/motor_left.csv"
keep 60 "$TMP/motor/motor_right.csv" >"$C/motor_log/motor_right_short.csv"

# gyro_trace: a simulated bifilar swing (column gyro), 4 s at 20 ms.
"$BIN" sim --scenario bifilar --duration 4 --out "$TMP/bifilar" --plant-set bench.bifilar.sample_period_s=0.02 >/dev/null
cp "$TMP/bifilar/bifilar.csv" "$C/gyro_trace/bifilar.csv"
keep 40 "$TMP/bifilar/bifilar.csv" >"$C/gyro_trace/bifilar_coarse.csv"

# mcap: the MCAP export of three rows and four columns of a square run (no
# config.yaml or summary.json beside them, so no attachments), zstd and
# uncompressed, and one cut short. (About 16 kB each: the JSON schemas of
# /telemetry and /log, in the data section and again in the summary.)
mkdir -p "$TMP/mcap"
"$BIN" sim --scenario square --duration 0.1 --out "$TMP/mcap_run" >/dev/null
head -n 4 "$TMP/mcap_run/telemetry.csv" | cut -d, -f1,2,34,36 >"$TMP/mcap/telemetry.csv"
for z in zstd none; do
  "$BIN" report "$TMP/mcap" --out "$TMP/mcap/report.html" --mcap --mcap-compression "$z" >/dev/null
  cp "$TMP/mcap/telemetry.mcap" "$C/mcap/square_$z.mcap"
done
head -c 1500 "$C/mcap/square_none.mcap" >"$C/mcap/cut.mcap"
# telemetry: the first rows of a square run (with truth) and of a damaged log.
"$BIN" sim --scenario square --duration 0.1 --out "$TMP/square" >/dev/null
head -n 9 "$TMP/square/telemetry.csv" >"$C/telemetry/square.csv"
head -n 5 "$TMP/square/telemetry.csv" | head -c -40 >"$C/telemetry/cut_mid_row.csv"
# (fuzz/corpus/telemetry/overflow_huge_count.csv, the input that found the
# overflow in the odometry replay, is kept across runs of this script.)

# rc_script: the shipped example and the long form (t and 6 channels, valid).
cp examples/rc_drive.csv "$C/rc_script/rc_drive.csv"
printf '# t, 6 channels, valid\n0,0,0,1,0,0,0,1\n1.5,0.2,-0.1,1,0,0,0,1\n2,0,0,0,0,0,0,0\n' >"$C/rc_script/long_form.csv"

# waypoints: the first byte picks the format (even: CSV, odd: YAML).
{ printf '0'; printf 'x_m,y_m,heading_rad\n1,0\n1,1\n0,1\n0,0,0\n'; } >"$C/waypoints/square.csv"
{ printf '1'; printf -- '- [1, 0]\n- [1, 1, 1.57]\n- {x: 0, y: 1}\n- {x: 0, y: 0, heading: 0}\n'; } >"$C/waypoints/square.yaml"

# live: what a live-server client sends. First byte (mod 4): 0 a text frame,
# 1 a binary frame, 2 a station command (next byte mod 6: the topic index),
# 3 a --listen value (fuzz/live_fuzz.cpp).
L="$C/live"
printf '0{"op":"subscribe","subscriptions":[{"id":1,"channelId":1},{"id":2,"channelId":8}]}' >"$L/subscribe"
printf '0{"op":"unsubscribe","subscriptionIds":[1,2]}' >"$L/unsubscribe"
printf '0{"op":"advertise","channels":[{"id":3,"topic":"/cmd/drive","encoding":"json","schemaName":"Drive"}]}' >"$L/advertise"
printf '0{"op":"unadvertise","channelIds":[3]}' >"$L/unadvertise"
printf '0{"op":"getParameters","parameterNames":["control.lqr.r"],"id":"g1"}' >"$L/get_parameters"
printf '0{"op":"setParameters","parameters":[{"name":"control.pid.theta.kp","value":-4.5,"type":"float64"},{"name":"control.lqr.q","value":[50,10,1000,0.1],"type":"float64_array"},{"name":"flag","value":true}],"id":"s1"}' >"$L/set_parameters"
printf '0{"op":"subscribeParameterUpdates","parameterNames":["control.lqr.r"]}' >"$L/subscribe_updates"
printf '1\001\003\000\000\000{"forward":0.5,"turn":-0.25}' >"$L/binary_drive"
printf '20{"arm":true}' >"$L/cmd_arm"
printf '21{"action":"start"}' >"$L/cmd_mission"
printf '22{"controller":"lqr"}' >"$L/cmd_controller"
printf '23{"forward":0.5,"turn":-0.25}' >"$L/cmd_drive"
printf '24{}' >"$L/cmd_save"
printf '3127.0.0.1:8080' >"$L/listen_v4"
printf '3[::1]:0' >"$L/listen_v6"

# board: the built-in boards as board --show writes them, without comments, and a bad one.
for b in bbblue-5x bbblue-4x-ti; do
  "$BIN" board --show "$b" | grep -v '^ *#' | sed 's/ *#.*$//' >"$C/board/$b.yaml"
done
sed 's/^\(  gyro_range_dps:\).*/\1 300/' "$C/board/bbblue-5x.yaml" >"$C/board/bad_gyro_range.yaml"

# rc_calibration: a calibration as rc-calibrate writes it, and the short form.
printf 'resolution: 2048\nchannels:\n  0: {min: 342, center: 1024, max: 1706}\n  1: {min: 338.5, center: 1023.25, max: 1710}\n  2: {min: 350, center: 1020, max: 1700, reverse: true}\nmap: {throttle: 2, turn: 1, arm: 4, mode: 5, aux1: 0, aux2: -1}\n' >"$C/rc_calibration/full.yaml"
printf 'channels: {}\n' >"$C/rc_calibration/empty_channels.yaml"

find "$C" -type f -size +10k -printf 'make_corpus.sh: %p is %s bytes (over 10 kB)\n'
echo "make_corpus.sh: $(find "$C" -type f | wc -l) files, $(du -sk "$C" | cut -f1) kB in $C/"
