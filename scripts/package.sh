#!/usr/bin/env bash
# Builds the Debian package of balancebot (docs/install.md):
#
#   bash scripts/package.sh amd64   the native Release build (build/):
#                                   build/packages/balancebot_VERSION_amd64.deb
#   bash scripts/package.sh armhf   the cross-build (build-armhf/, as
#                                   scripts/cross-test.sh makes it):
#                                   build-armhf/packages/balancebot_VERSION_armhf.deb
#   bash scripts/package.sh         both, amd64 first
#
# VERSION is the project's version and Debian revision (0.1.0-1). Each builds
# the program (and, for amd64, the Python module), generates the man pages
# and bash completion from the program (the package-files target: help2man,
# `balancebot bash-completion`; under qemu for armhf) and runs CPack's DEB
# generator, which computes the dependencies with dpkg-shlibdeps. Then it
# prints the package's fields and files (dpkg-deb) and, when lintian is
# installed, its lintian tags; for armhf it checks that the packaged
# program is an ARM binary and runs it, unpacked, under qemu-user
# (--version, design). Prints the wall time of each stage; exits non-zero on
# any failure.
#   BB_PACKAGE_JOBS=N   parallel build jobs (default: nproc)
#   BB_BUILD=DIR        the native build directory (default build/)
#   BB_CROSS_BUILD=DIR  the cross-build directory (default build-armhf/)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
JOBS="${BB_PACKAGE_JOBS:-$(nproc)}"
archs=("$@")
((${#archs[@]})) || archs=(amd64 armhf)
for a in "${archs[@]}"; do
  case $a in
    amd64|armhf) ;;
    -h|--help) sed -n '2,23p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "package.sh: unknown architecture '$a' (amd64, armhf)" >&2; exit 2 ;;
  esac
done
command -v help2man >/dev/null || { echo "package.sh: help2man missing (bash scripts/install-deps.sh installs it)" >&2; exit 2; }
command -v dpkg-shlibdeps >/dev/null || { echo "package.sh: dpkg-shlibdeps missing (apt-get install dpkg-dev)" >&2; exit 2; }
export CCACHE_BASEDIR="$ROOT"
# The man pages' date: the last commit's, so a rebuild of one commit is the same.
SOURCE_DATE_EPOCH=$(git -C "$ROOT" log -1 --format=%ct 2>/dev/null || date +%s)
export SOURCE_DATE_EPOCH

package() {  # package ARCH BUILD_DIR TARGET...
  local arch=$1 build=$2
  shift 2
  local t0 t1 t2
  t0=$(date +%s)
  cmake --build "$build" -j"$JOBS" --target "$@" package-files
  t1=$(date +%s)
  rm -rf "$build/packages"
  # DEB_HOST_ARCH: dpkg-shlibdeps (run by CPack) reads the binary with that
  # architecture's objdump and finds its libraries in its multiarch directories.
  (cd "$build" && DEB_HOST_ARCH=$arch cpack -G DEB -B "$build/packages" >/dev/null) ||
    { echo "package.sh: cpack failed for $arch (see $build/packages/_CPack_Packages/)" >&2; return 1; }
  rm -rf "$build/packages/_CPack_Packages"
  local deb
  deb=$(ls "$build"/packages/balancebot_*_"$arch".deb 2>/dev/null) ||
    { echo "package.sh: no balancebot_*_$arch.deb in $build/packages" >&2; return 1; }
  t2=$(date +%s)
  dpkg-deb --field "$deb" Package Version Architecture Installed-Size Depends
  echo "files: $(dpkg-deb --contents "$deb" | grep -vc '/$')"
  if command -v lintian >/dev/null; then
    echo "lintian:"
    lintian -I "$deb" 2>&1 | grep -v "running with root privileges" || true
  else
    echo "lintian not installed: not checked"
  fi
  echo "package.sh: $arch: build $((t1 - t0)) s, package $((t2 - t1)) s, $(stat -c %s "$deb") bytes: $deb"
}

for arch in "${archs[@]}"; do
  if [[ $arch == amd64 ]]; then
    [[ $(dpkg --print-architecture) == amd64 ]] ||
      { echo "package.sh: amd64 is built natively, and this machine is $(dpkg --print-architecture)" >&2; exit 2; }
    BUILD="${BB_BUILD:-$ROOT/build}"
    cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null
    targets=(balancebot)
    grep -q '^BB_PYTHON:BOOL=ON' "$BUILD/CMakeCache.txt" && targets+=(balancebot_python)
    package amd64 "$BUILD" "${targets[@]}"
  else
    # The cross-build's configuration (the armhf yaml-cpp package, the
    # toolchain), as scripts/cross-test.sh sets it up; it installs the :armhf
    # packages and qemu if they are missing.
    BUILD="${BB_CROSS_BUILD:-$ROOT/build-armhf}"
    if [[ ! -f "$BUILD/cross-packages/yaml-cpp/yaml-cpp-config.cmake" ]] || ! command -v arm-linux-gnueabihf-g++ >/dev/null; then
      echo "package.sh: setting up the cross-build (scripts/cross-test.sh's install and configure; no tests)"
      BB_CROSS_SETUP_ONLY=1 bash "$ROOT/scripts/cross-test.sh"
    fi
    cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_TOOLCHAIN_FILE="$ROOT/cmake/armhf-toolchain.cmake" \
      -Dyaml-cpp_DIR="$BUILD/cross-packages/yaml-cpp" >/dev/null
    package armhf "$BUILD" balancebot
    deb=$(ls "$BUILD"/packages/balancebot_*_armhf.deb)
    # The packaged program is an ARM binary and runs: unpacked and started
    # under qemu-user, with the :armhf libraries the package depends on (the
    # same -L as the tests'). file(1) reads the unpacked file, not a pipe: it
    # stops reading early, and pipefail would take the writer's SIGPIPE.
    unpacked=$(mktemp -d)
    dpkg -x "$deb" "$unpacked"
    [[ $(file -b "$unpacked/usr/bin/balancebot") == *ARM* ]] ||
      { echo "package.sh: /usr/bin/balancebot in $deb is not an ARM binary" >&2; exit 1; }
    qemu_root=/usr/arm-linux-gnueabihf
    [[ -e /lib/ld-linux-armhf.so.3 ]] && qemu_root=/
    qemu-arm-static -L "$qemu_root" "$unpacked/usr/bin/balancebot" --version &&
      qemu-arm-static -L "$qemu_root" "$unpacked/usr/bin/balancebot" design > "$unpacked/design.txt" &&
      grep -q LQR "$unpacked/design.txt" ||
      { echo "package.sh: the unpacked armhf program does not run under qemu ($unpacked)" >&2; exit 1; }
    echo "package.sh: armhf: the unpacked program runs under qemu (--version, design)"
    rm -r "$unpacked"
  fi
done
