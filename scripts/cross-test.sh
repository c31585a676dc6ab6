#!/usr/bin/env bash
# Cross-builds balancebot for armhf (32-bit ARM hard-float, the BeagleBone
# Blue) and runs the unit tests under qemu-user.
#
#   bash scripts/cross-test.sh            # install what is missing, build, test
#   bash scripts/cross-test.sh --no-install   # only build and test
#   BB_CROSS_JOBS=2 BB_CROSS_FILTER='Dsm*:Supervisor*' bash scripts/cross-test.sh
#   bash scripts/cross-test.sh --no-install --bench   # also the per-tick benchmarks under qemu
#   BB_CROSS_SETUP_ONLY=1 bash scripts/cross-test.sh  # install and configure only (scripts/package.sh armhf)
#
# Installs (apt-get, only what is missing, safe to run again) Debian's
# crossbuild-essential-armhf, qemu-user-static and the :armhf development
# packages balancebot links against, after `dpkg --add-architecture armhf`.
# Builds into build-armhf/ (git-ignored) with cmake/armhf-toolchain.cmake and
# runs build-armhf/balancebot_tests under qemu. Tests that need a browser,
# npm or the host's balancebot program (tests/*_test.sh) are host-only and not
# run here. Prints the wall time of each stage and exits non-zero on failure.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="${BB_CROSS_BUILD:-$ROOT/build-armhf}"
JOBS="${BB_CROSS_JOBS:-2}"
# Two tests expect the kernel's ENOTTY for the I2C_SLAVE ioctl on a plain
# file; qemu-user does not forward that ioctl and answers ENOSYS itself, so
# they are left out under the emulator (they run on x86 and on the board).
FILTER="${BB_CROSS_FILTER:-*-HwCheck.MissingDevicesAreEachNamed:I2cBus.PlainFileIsNotAnI2cDevice}"
INSTALL=1
BENCH=0
for arg in "$@"; do
  case $arg in
    --no-install) INSTALL=0 ;;
    --bench) BENCH=1 ;;
    *) echo "cross-test: unknown option $arg (--no-install, --bench)" >&2; exit 2 ;;
  esac
done
TRIPLE=arm-linux-gnueabihf
t0=$(date +%s)

# Target packages: the same libraries scripts/install-deps.sh installs for the
# host. Header-only ones (Eigen, CLI11, nlohmann-json) are Architecture: all and
# serve both architectures; the compiled ones need their :armhf build.
# libyaml-cpp-dev is not Multi-Arch in Debian 12: installing libyaml-cpp-dev:armhf
# REMOVES the host's libyaml-cpp-dev. So only the armhf shared library
# (libyaml-cpp0.7:armhf, Multi-Arch: same) is installed, the host package's
# headers are shared, and a small CMake package for the armhf library is
# written into the build directory (below). apt runs with --no-remove, so it
# never takes a host package away.
ARMHF_PACKAGES=(
  libyaml-cpp0.7:armhf
  libgtest-dev:armhf libgmock-dev:armhf
  libbenchmark-dev:armhf
  libzstd-dev:armhf  # Multi-Arch: same, beside the host's libzstd-dev
)
# The board drivers use libgpiod once scripts/install-deps.sh installs it.
grep -q "libgpiod-dev" "$ROOT/scripts/install-deps.sh" && ARMHF_PACKAGES+=(libgpiod-dev:armhf)
HOST_PACKAGES=(
  crossbuild-essential-armhf qemu-user-static
  libeigen3-dev libcli11-dev nlohmann-json3-dev libyaml-cpp-dev cmake
)

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

if ((INSTALL)); then
  if [[ $(id -u) -ne 0 ]]; then SUDO=sudo; else SUDO=; fi
  if ! dpkg --print-foreign-architectures | grep -qx armhf; then
    echo "cross-test: dpkg --add-architecture armhf"
    $SUDO dpkg --add-architecture armhf
    NEED_UPDATE=1
  fi
  missing=()
  for p in "${HOST_PACKAGES[@]}" "${ARMHF_PACKAGES[@]}"; do installed "$p" || missing+=("$p"); done
  if ((${#missing[@]})); then
    echo "cross-test: installing ${missing[*]}"
    $SUDO apt-get -o DPkg::Lock::Timeout=600 update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get -o DPkg::Lock::Timeout=600 install -y -qq \
      --no-install-recommends --no-remove "${missing[@]}"
  elif [[ -n "${NEED_UPDATE:-}" ]]; then
    $SUDO apt-get -o DPkg::Lock::Timeout=600 update -qq
  else
    echo "cross-test: all cross-build packages present"
  fi
fi
for tool in $TRIPLE-g++ qemu-arm-static; do
  command -v "$tool" >/dev/null || { echo "cross-test: $tool missing (run without --no-install)" >&2; exit 2; }
done
t1=$(date +%s)

# yaml-cpp for armhf: the imported target `yaml-cpp` over the armhf shared
# library and the shared headers (see ARMHF_PACKAGES above).
YAML_SO=$(ls /usr/lib/$TRIPLE/libyaml-cpp.so.0.* 2>/dev/null | head -1)
[[ -n "$YAML_SO" ]] || { echo "cross-test: /usr/lib/$TRIPLE/libyaml-cpp.so.0.* missing (install libyaml-cpp0.7:armhf)" >&2; exit 2; }
[[ -f /usr/include/yaml-cpp/yaml.h ]] || { echo "cross-test: yaml-cpp headers missing (install libyaml-cpp-dev)" >&2; exit 2; }
mkdir -p "$BUILD/cross-packages/yaml-cpp"
cat > "$BUILD/cross-packages/yaml-cpp/yaml-cpp-config.cmake" <<CMAKE
# Written by scripts/cross-test.sh: yaml-cpp for $TRIPLE (see that script).
if(NOT TARGET yaml-cpp)
  add_library(yaml-cpp SHARED IMPORTED)
  set_target_properties(yaml-cpp PROPERTIES IMPORTED_LOCATION "$YAML_SO"
                        INTERFACE_INCLUDE_DIRECTORIES "/usr/include")
endif()
CMAKE

export CCACHE_BASEDIR="$ROOT"
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_TOOLCHAIN_FILE="$ROOT/cmake/armhf-toolchain.cmake" \
  -Dyaml-cpp_DIR="$BUILD/cross-packages/yaml-cpp" >/dev/null
# scripts/package.sh armhf: the packages and the configuration only.
if [[ -n "${BB_CROSS_SETUP_ONLY:-}" ]]; then
  echo "cross-test: $BUILD configured (BB_CROSS_SETUP_ONLY: not built, not tested)"
  exit 0
fi
cmake --build "$BUILD" -j"$JOBS" --target balancebot_tests balancebot
file "$BUILD/balancebot_tests" | grep -q "ARM" || { echo "cross-test: balancebot_tests is not an ARM binary" >&2; exit 1; }
t2=$(date +%s)

# Run the test binary directly under qemu (the same emulator line as
# CMAKE_CROSSCOMPILING_EMULATOR, whose comment says why -L is / when the
# multiarch libc6:armhf is installed); the working directory is the source
# tree, as for ctest.
QEMU_ROOT=/usr/$TRIPLE
[[ -e /lib/ld-linux-armhf.so.3 ]] && QEMU_ROOT=/
status=0
(cd "$ROOT" && qemu-arm-static -L "$QEMU_ROOT" "$BUILD/balancebot_tests" \
   --gtest_filter="$FILTER" --gtest_brief=1) || status=$?
t3=$(date +%s)
if ((BENCH)); then
  # The per-tick costs (control step, driver reads, one robot tick) under
  # qemu-user: an emulator's figures, for reference only, not the board's.
  cmake --build "$BUILD" -j"$JOBS" --target balancebot_bench
  (cd "$ROOT" && qemu-arm-static -L "$QEMU_ROOT" "$BUILD/balancebot_bench" \
     --benchmark_filter='BM_ControlStep|BM_MpuRead|BM_EncoderRead|BM_BatteryRead|BM_RobotBackendTick' \
     --benchmark_min_time=0.2) || status=$?
fi
t4=$(date +%s)
echo "cross-test: install/check $((t1 - t0)) s, build $((t2 - t1)) s, tests under qemu $((t3 - t2)) s, bench $((t4 - t3)) s, total $((t4 - t0)) s"
if ((status)); then echo "cross-test: FAILED (exit $status)"; else echo "cross-test: PASSED"; fi
exit "$status"
