# balancebot's service (docs/service.md): what `balancebot run --service
# /etc/balancebot/service.yaml` runs when systemd starts it at boot
# (sudo systemctl enable --now balancebot). A configuration file of the
# package: an upgrade keeps your edits. Check it without the robot:
#   balancebot run --board pil --service /etc/balancebot/service.yaml
# Relative paths are relative to this file's folder.

# The robot configuration (balancebot config > robot.yaml makes one; every key
# is documented in it).
config: /etc/balancebot/robot.yaml
# auto: the built-in board `balancebot board --detect` finds; or a built-in
# board's name (bbblue-5x, bbblue-4x-ti), or a board file.
board: auto
# What MODE steps through while disarmed, in order (balance, square, rc); the
# green LED blinks the selected one's number.
missions: [balance, square, rc]
# Each armed session's folder (YYYYmmdd-HHMMSS) goes here; the newest
# keep_runs are kept.
runs_dir: /var/lib/balancebot/runs
keep_runs: 20
# The square mission.
square:
  side_m: 1.0
  laps: 1
  direction: ccw
# The radio's calibration from `balancebot rc-calibrate` (default: nominal
# stick travel):
# rc_calibration: /etc/balancebot/rc-calibration.yaml
