#!/usr/bin/env bash
# The amd64 Debian package as a user meets it (docs/install.md): builds it
# with scripts/package.sh in the tree of the given program, checks its fields
# and files with dpkg-deb (dependencies computed by dpkg-shlibdeps, a man page
# per subcommand, the bash completion, the Python module, the DEP-5
# copyright), runs lintian, unpacks it into a scratch root with `dpkg -x` and
# runs the unpacked program there: --version, design, sim (with the seed
# configuration it ships), man -l of a page, and completion of `balancebot s`
# with the completion script sourced; the service: its unit (ExecStart,
# Restart, the hardening that must and must not be there, accepted by
# `systemd-analyze verify`), enabled or started by no maintainer script, and
# /etc/balancebot/{service,robot}.yaml as conffiles, the shipped service file
# accepted by the unpacked program (run --board pil --service). Labelled slow (a package build): in the
# suite of `scripts/test.sh --full`, and of plain ctest.
# Then installed by dpkg into a throw-away root, reinstalled over a user's
# edit of a conffile (kept), removed (the conffiles stay) and purged.
# $1 = path to the balancebot binary (its build directory is packaged).
set -euo pipefail
BIN=$(realpath "${1:-build/balancebot}")
ROOT=$(cd "$(dirname "$0")/.." && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

BB_BUILD=$(dirname "$BIN") bash "$ROOT/scripts/package.sh" amd64 > "$T/package.log" 2>&1 ||
  { cat "$T/package.log" >&2; fail "scripts/package.sh amd64"; }
version=$("$BIN" --version | awk '{print $2}')
DEB=$(dirname "$BIN")/packages/balancebot_${version}-1_amd64.deb
[[ -f $DEB ]] || fail "no $DEB"

# Fields: the dependencies come from the binary's libraries (dpkg-shlibdeps),
# so each library it links appears with a version.
[[ $(dpkg-deb --field "$DEB" Package) == balancebot ]] || fail "Package field"
[[ $(dpkg-deb --field "$DEB" Architecture) == amd64 ]] || fail "Architecture field"
depends=$(dpkg-deb --field "$DEB" Depends)
for lib in libc6 libstdc++6 libyaml-cpp0.7 libgpiod2 libzstd1; do
  [[ ", $depends" == *", $lib (>= "[0-9]* ]] || fail "Depends lacks $lib (>= ...): $depends"
done
grep -q "python3-numpy" <<< "$depends" || fail "Depends lacks python3-numpy (the module's arrays): $depends"

# Files.
dpkg-deb --contents "$DEB" | awk '{print $6}' | sed 's|^\./|/|' > "$T/files"
mapfile -t subs < <("$BIN" --help | awk '/^Subcommands:/ {on = 1; next} on && /^  [a-z]/ {print $1}')
(( ${#subs[@]} >= 13 )) || fail "found ${#subs[@]} subcommands in balancebot --help"
want=(/usr/bin/balancebot /usr/share/balancebot/config/seed.yaml
      /usr/share/balancebot/boards/bbblue-4x-ti.yaml /usr/share/balancebot/boards/bbblue-5x.yaml
      /usr/share/doc/balancebot/copyright /usr/share/doc/balancebot/changelog.Debian.gz
      /usr/share/doc/balancebot/README.md /usr/share/doc/balancebot/docs/install.md
      /usr/share/bash-completion/completions/balancebot /usr/share/man/man1/balancebot.1.gz
      /lib/systemd/system/balancebot.service /etc/balancebot/service.yaml /etc/balancebot/robot.yaml)
for sub in "${subs[@]}"; do want+=("/usr/share/man/man1/balancebot-$sub.1.gz"); done
for f in "${want[@]}"; do grep -qx "$f" "$T/files" || fail "$DEB has no $f"; done
grep -Eq '^/usr/lib/python3/dist-packages/balancebot\.cpython-[0-9]+-x86_64-linux-gnu\.so$' "$T/files" ||
  fail "$DEB has no Python module in /usr/lib/python3/dist-packages"
grep -E '^/(opt|usr/local)/' "$T/files" && fail "$DEB installs in /opt or /usr/local"
grep -E '^/etc/.' "$T/files" | grep -vxE '/etc/balancebot/|/etc/balancebot/(service|robot)\.yaml' && fail "$DEB installs other files in /etc"

# The configuration in /etc is conffiles (an upgrade keeps the user's edits);
# no maintainer script (nothing enables or starts the service).
dpkg-deb --control "$DEB" "$T/control"
[[ $(cat "$T/control/conffiles") == $'/etc/balancebot/robot.yaml\n/etc/balancebot/service.yaml' ]] ||
  fail "conffiles: $(cat "$T/control/conffiles")"
for script in preinst postinst prerm postrm; do [[ ! -e $T/control/$script ]] || fail "$DEB has a $script"; done

# lintian: no error or warning (the remaining informational tags are
# explained in docs/install.md).
if command -v lintian >/dev/null; then
  lintian "$DEB" > "$T/lintian" 2>&1 || true
  grep -v "running with root privileges" "$T/lintian" > "$T/lintian.tags" || true
  grep -E '^[EW]: ' "$T/lintian.tags" && fail "lintian errors or warnings on $DEB"
  grep -vE '^I: balancebot: (hardening-no-fortify-functions|package-supports-alternative-init-but-no-init.d-script) ' "$T/lintian.tags" &&
    fail "lintian tag not explained in docs/install.md"
else
  fail "lintian missing (scripts/install-deps.sh installs it)"
fi

# Unpacked into a scratch root and run from there.
dpkg -x "$DEB" "$T/root"
R=$T/root
B=$R/usr/bin/balancebot
[[ $("$B" --version) == "balancebot $version" ]] || fail "unpacked --version: $("$B" --version)"
"$B" design > "$T/design.txt" || fail "unpacked design"
grep -q "LQR" "$T/design.txt" || fail "unpacked design printed no LQR"
# The built-in boards and robot are the files it ships.
for f in "$R"/usr/share/balancebot/boards/*.yaml; do
  diff -u "$f" <("$B" board --show "$(basename "$f" .yaml)") || fail "$f differs from the unpacked board --show"
done
diff -u "$R/usr/share/balancebot/config/seed.yaml" <("$B" config) || fail "seed.yaml differs from the unpacked config"
diff -u "$R/etc/balancebot/robot.yaml" <("$B" config) || fail "/etc/balancebot/robot.yaml differs from the unpacked config"

# The unit: what it runs, how it restarts, the hardening it must have and the
# ones it must not (a read-only /sys, hidden devices, no SCHED_FIFO), accepted
# by systemd; verified as a copy whose ExecStart is the unpacked program
# (verify needs it to exist; the man page it names is checked above, not
# through man's path).
U=$R/lib/systemd/system/balancebot.service
for line in "ExecStart=/usr/bin/balancebot run --service /etc/balancebot/service.yaml" Restart=on-failure ProtectSystem=strict \
            StateDirectory=balancebot ProtectHome=yes NoNewPrivileges=yes LimitRTPRIO=99 LimitMEMLOCK=infinity \
            "RestrictAddressFamilies=AF_UNIX AF_INET AF_INET6" LockPersonality=yes WantedBy=multi-user.target; do
  grep -qx "$line" "$U" || fail "balancebot.service lacks $line"
done
grep -E '^(ProtectKernelTunables|PrivateDevices|ProtectClock|RestrictRealtime)=' "$U" && fail "balancebot.service hides or freezes what the loop needs"
if command -v systemd-analyze >/dev/null; then
  mkdir "$T/unit" && sed "s|^ExecStart=/usr/bin/balancebot |ExecStart=$B |" "$U" > "$T/unit/balancebot.service"
  systemd-analyze verify --man=no "$T/unit/balancebot.service" > "$T/verify" 2>&1 || { cat "$T/verify"; fail "systemd-analyze verify"; }
  [[ ! -s $T/verify ]] || { cat "$T/verify"; fail "systemd-analyze verify has findings"; }
else
  fail "systemd-analyze missing"
fi
# The shipped service file, with its runs and the robot it names here, is accepted and waits disarmed.
sed -e "s|^config: .*|config: $R/etc/balancebot/robot.yaml|" -e "s|^runs_dir: .*|runs_dir: $T/runs|" -e "s|^missions: .*|missions: [balance, square]|" \
  "$R/etc/balancebot/service.yaml" > "$T/service.yaml"
printf '0.5,mode,0\n' > "$T/idle.csv"
(cd "$T" && "$B" run --board pil --service "$T/service.yaml" --pil-buttons "$T/idle.csv" --out "$T/pil" 2> "$T/service.err") ||
  { cat "$T/service.err"; fail "the shipped service file with run --board pil --service"; }
grep -q "^service: ready, disarmed; missions balance, square" "$T/service.err" || fail "service start-up: $(cat "$T/service.err")"
(cd "$T" && "$B" sim --scenario balance --duration 2 --config "$R/usr/share/balancebot/config/seed.yaml" --out "$T/balance" --quiet > "$T/balance.log") ||
  fail "unpacked sim --scenario balance"
(cd "$T" && "$B" sim --scenario square --out "$T/square" --quiet > "$T/square.log") || fail "unpacked sim --scenario square"
for f in telemetry.csv summary.json report.html; do [[ -s $T/square/$f ]] || fail "unpacked sim wrote no $f"; done
[[ $(jq -r .fell "$T/square/summary.json") == false ]] || fail "the unpacked square run fell"

# A man page reads, and says what --help says.
MANWIDTH=1000 man -P cat -l "$R/usr/share/man/man1/balancebot-sim.1.gz" > "$T/man.txt" 2>/dev/null || fail "man -l balancebot-sim.1.gz"
grep -Eq "balancebot-sim +- +Run +a +scenario" "$T/man.txt" || fail "man page NAME: $(head -5 "$T/man.txt")"
for opt in $("$B" sim --help | grep -oE '^  (-[a-z],)?--[a-z-]+' | sed 's/.*--/--/'); do
  grep -q -- "$opt" "$T/man.txt" || fail "balancebot-sim(1) lacks $opt"
done

# Bash completion from the unpacked script: subcommands, scenario names.
complete_words() {  # complete_words WORD... : what <TAB> after them offers
  bash --norc --noprofile -c 'source "$1"; shift; COMP_WORDS=("$@"); COMP_CWORD=$(($# - 1)); _balancebot; printf "%s\n" "${COMPREPLY[@]}"' \
    _ "$R/usr/share/bash-completion/completions/balancebot" "$@"
}
[[ $(complete_words balancebot s | tr '\n' ' ') == "sim sweep " ]] || fail "balancebot s<TAB>: $(complete_words balancebot s)"
[[ $(complete_words balancebot sim --scenario sq) == square ]] || fail "sim --scenario sq<TAB>: $(complete_words balancebot sim --scenario sq)"
[[ $(complete_words balancebot run --mission ba) == balance ]] || fail "run --mission ba<TAB>"
# Captured before grep: grep -q stops at its match, and a long reply (--board
# also offers the files in the working directory) would then die of SIGPIPE,
# which pipefail reports as a failure.
mkdir "$T/cwd" && touch "$T/cwd/my-board.yaml" "$T/cwd/f"{1..3000}
boards=$(cd "$T/cwd" && complete_words balancebot run --board '')
grep -qx my-board.yaml <<< "$boards" || fail "run --board <TAB> lacks the board file in the working directory"
grep -qx bbblue-5x <<< "$boards" || fail "run --board <TAB> lacks bbblue-5x: $boards"
grep -qx pil:bbblue-5x <<< "$boards" || fail "run --board <TAB> lacks pil:bbblue-5x"
grep -qx -- --realtime <<< "$(complete_words balancebot sim --rea)" || fail "sim --rea<TAB>"

# The Python module imports from the unpacked tree with Debian's python3.
if [[ -x /usr/bin/python3 ]]; then
  PYTHONPATH=$R/usr/lib/python3/dist-packages /usr/bin/python3 -c \
    'import balancebot, sys; sys.exit(0 if balancebot.__version__ == sys.argv[1] else 1)' "$version" ||
    fail "the unpacked Python module does not import"
fi
# Installed, upgraded and removed by dpkg in a throw-away root with a dpkg
# database of its own (the libraries it depends on are this machine's, not
# the root's: --force-depends). No maintainer scripts run (it has none).
D=$T/dpkg-root
mkdir -p "$D/var/lib/dpkg/info" "$D/var/lib/dpkg/updates" "$D/var/lib/dpkg/triggers"
touch "$D/var/lib/dpkg/status" "$D/var/lib/dpkg/available"
dpkg_root() { dpkg --root="$D" --force-depends --force-not-root --log=/dev/null "$@" > "$T/dpkg.log" 2>&1 || { cat "$T/dpkg.log" >&2; fail "dpkg $*"; }; }
dpkg_root -i "$DEB"
[[ $(dpkg --root="$D" -s balancebot | awk '/^Status:/ {print $2, $3, $4}') == "install ok installed" ]] || fail "dpkg -i: not installed"
[[ $("$D/usr/bin/balancebot" --version) == "balancebot $version" ]] || fail "installed --version"
"$D/usr/bin/balancebot" sim --scenario balance --duration 2 --config "$D/etc/balancebot/robot.yaml" --out "$T/installed-run" --quiet > /dev/null ||
  fail "installed sim with the installed /etc/balancebot/robot.yaml"
# An upgrade (the same package again) keeps the user's edit of a conffile.
echo "# edited by the user" >> "$D/etc/balancebot/robot.yaml"
dpkg_root -i "$DEB"
tail -1 "$D/etc/balancebot/robot.yaml" | grep -qx "# edited by the user" || fail "reinstalling overwrote the user's /etc/balancebot/robot.yaml"
# Removed: the program goes, the configuration stays; purged: it goes too,
# and nothing of the package is left.
dpkg_root -r balancebot
[[ ! -e $D/usr/bin/balancebot && ! -e $D/lib/systemd/system/balancebot.service ]] || fail "dpkg -r left the program or the unit"
[[ -f $D/etc/balancebot/robot.yaml && -f $D/etc/balancebot/service.yaml ]] || fail "dpkg -r removed the conffiles"
dpkg_root -P balancebot
left=$(cd "$D" && find . -path ./var/lib/dpkg -prune -o -type f -print)
[[ -z $left ]] || fail "dpkg -P left files: $left"

echo "package_test: $(basename "$DEB"), $(stat -c %s "$DEB") bytes, $(grep -vc '/$' "$T/files") files; Depends: $depends"
