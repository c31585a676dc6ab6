#!/usr/bin/env bash
# Generates the package's files that come from the program itself, so they
# cannot drift from it (cmake/packaging.cmake's package-files target runs it):
#
#   bash scripts/gen-package-files.sh BIN OUTDIR CHANGELOG
#
#   OUTDIR/man/balancebot.1.gz, balancebot-SUB.1.gz   help2man over `BIN --help`
#                                  and each `BIN SUB --help`
#   OUTDIR/completion/balancebot   `BIN bash-completion` (the hidden subcommand
#                                  that walks the command table)
#   OUTDIR/changelog.Debian.gz     CHANGELOG (packaging/changelog), gzip -9n
#
# BB_EMULATOR (e.g. "qemu-arm-static -L /") runs a cross-built BIN.
# SOURCE_DATE_EPOCH, when set, dates the man pages (reproducible builds).
set -euo pipefail
BIN=$(realpath "$1")
OUT=$2
CHANGELOG=$3
read -r -a EMU <<< "${BB_EMULATOR:-}"
command -v help2man >/dev/null || { echo "gen-package-files: help2man missing (apt-get install help2man; scripts/install-deps.sh installs it)" >&2; exit 2; }
rm -rf "$OUT/man" "$OUT/completion"
mkdir -p "$OUT/man" "$OUT/completion" "$OUT/wrappers"
run() { "${EMU[@]}" "$BIN" "$@"; }

# The program runs as "balancebot" (argv[0]), so its usage lines say so.
if ((${#EMU[@]})); then
  launch="exec ${EMU[*]} -0 balancebot $BIN"
else
  launch="exec -a balancebot $BIN"
fi

mapfile -t subs < <(run --help | awk '/^SUBCOMMANDS:|^Subcommands:/ {on = 1; next} on && /^  [a-z]/ {print $1}')
((${#subs[@]} >= 13)) || { echo "gen-package-files: found ${#subs[@]} subcommands in balancebot --help" >&2; exit 1; }

see_also=$(printf '.BR balancebot-%s (1),\n' "${subs[@]}" | sed '$ s/,$//')
cat > "$OUT/wrappers/top.h2m" <<H2M
[SEE ALSO]
Each subcommand has a page of its own:
$see_also
.PP
The documentation in /usr/share/doc/balancebot/ (README.md, docs/).
H2M
printf '[SEE ALSO]\n.BR balancebot (1)\n.PP\nThe documentation in /usr/share/doc/balancebot/ (docs/commands.md: every option, with examples).\n' \
  > "$OUT/wrappers/sub.h2m"

# balancebot(1): the top-level help.
cat > "$OUT/wrappers/balancebot" <<SH
#!/usr/bin/env bash
$launch "\$@"
SH
chmod +x "$OUT/wrappers/balancebot"
help2man --no-info --no-discard-stderr --section=1 \
  --name="design, simulate, run and analyse two-wheeled self-balancing robots" \
  --include="$OUT/wrappers/top.h2m" --output="$OUT/man/balancebot.1" "$OUT/wrappers/balancebot"

# balancebot-SUB(1): each subcommand's help, under its page's name
# (help2man takes the name from --version's first word).
version=$(run --version | awk '{print $2}')
[[ -n $version ]] || { echo "gen-package-files: no version from $BIN --version" >&2; exit 1; }
for sub in "${subs[@]}"; do
  w="$OUT/wrappers/balancebot-$sub"
  cat > "$w" <<SH
#!/usr/bin/env bash
if [[ \${1:-} == --version ]]; then echo "balancebot-$sub $version"; exit 0; fi
$launch $sub "\$@"
SH
  chmod +x "$w"
  name=$(run "$sub" --help | sed -n 1p)  # read to the end: head would close the pipe on a help longer than a pipe write (SIGPIPE, exit 141 under pipefail)
  help2man --no-info --no-discard-stderr --section=1 --name="$name" \
    --include="$OUT/wrappers/sub.h2m" --output="$OUT/man/balancebot-$sub.1" "$w"
done
for page in "$OUT"/man/*.1; do gzip -9nf "$page"; done

run bash-completion > "$OUT/completion/balancebot"
bash -n "$OUT/completion/balancebot"
gzip -9nc "$CHANGELOG" > "$OUT/changelog.Debian.gz"
rm -rf "$OUT/wrappers"
echo "gen-package-files: $((${#subs[@]} + 1)) man pages, bash completion, changelog.Debian.gz in $OUT"
