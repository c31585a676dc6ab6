# CMake toolchain file: cross-compile balancebot for 32-bit ARM hard-float
# (armhf, e.g. the BeagleBone Blue's Cortex-A8) with Debian's
# crossbuild-essential-armhf and the :armhf development packages installed
# through multiarch (see scripts/cross-test.sh, which installs them).
#
#   cmake -S . -B build-armhf -DCMAKE_TOOLCHAIN_FILE=cmake/armhf-toolchain.cmake
#
# Test programs run on the build machine through qemu-user
# (CMAKE_CROSSCOMPILING_EMULATOR), so ctest and gtest_discover_tests work.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(BB_CROSS_TRIPLE arm-linux-gnueabihf)

set(CMAKE_C_COMPILER ${BB_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${BB_CROSS_TRIPLE}-g++)
# Debian multiarch: armhf libraries live in /usr/lib/arm-linux-gnueabihf and
# their CMake packages in /usr/lib/arm-linux-gnueabihf/cmake; headers are
# shared in /usr/include. CMAKE_LIBRARY_ARCHITECTURE makes find_package look there.
set(CMAKE_LIBRARY_ARCHITECTURE ${BB_CROSS_TRIPLE})
set(CMAKE_FIND_ROOT_PATH /usr/${BB_CROSS_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)  # build tools come from the host
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
# pkg-config (libgpiod) must find the armhf .pc files, not the host's.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/${BB_CROSS_TRIPLE}/pkgconfig:/usr/share/pkgconfig)

# GCC 12 for ARM reports two things the x86 build does not: a note that the
# ABI of some argument passing changed in GCC 7.1 (-Wpsabi; irrelevant, the
# whole program is built with one compiler), and -Wnull-dereference inside
# Eigen's inlined reductions (squaredNorm, maxCoeff in analysis/motor_id.cpp),
# where no pointer can be null. They stay visible as warnings but do not stop
# the cross-build; every other warning is still an error.
set(CMAKE_CXX_FLAGS_INIT "-Wno-psabi -Wno-error=null-dereference")

# Run target programs (tests, test discovery) under qemu-user. -L is where the
# emulator finds the armhf dynamic loader. With Debian's multiarch libc6:armhf
# installed (the :armhf development packages pull it in) that is / : the
# loader, libc and the libraries the program links against then come from one
# glibc build. The cross toolchain's own copy (/usr/arm-linux-gnueabihf, from
# libc6-armhf-cross) can be an older build than libc6:armhf; mixing the two
# crashed every program that starts a thread (SIGSEGV at address 0x8 in
# pthread_create under qemu-user 7.2). It is used only without libc6:armhf.
find_program(BB_QEMU_ARM NAMES qemu-arm-static qemu-arm)
if(EXISTS /lib/ld-linux-armhf.so.3)
  set(BB_QEMU_SYSROOT /)
else()
  set(BB_QEMU_SYSROOT /usr/${BB_CROSS_TRIPLE})
endif()
if(BB_QEMU_ARM)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${BB_QEMU_ARM} -L ${BB_QEMU_SYSROOT})
else()
  message(WARNING "qemu-arm not found: armhf test programs cannot run on this machine")
endif()
