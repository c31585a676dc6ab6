# Sanitizer and fuzzing builds (docs/testing.md), included once from the top
# CMakeLists.txt before the first target is defined.
#
#   BB_SANITIZE=ON  AddressSanitizer + UndefinedBehaviorSanitizer on every target
#                   (scripts/sanitize.sh builds it into build-asan/).
#   BB_FUZZ=ON      also the libFuzzer targets of fuzz/ (clang only; implies the
#                   same sanitizers). scripts/sanitize.sh configures build-asan/
#                   with both, and scripts/fuzz.sh builds the targets there.
#
# Every report is fatal (-fno-sanitize-recover=all), so a finding fails the
# test or the fuzz run that triggered it.
option(BB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BB_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)

if(BB_SANITIZE OR BB_FUZZ)
  set(BB_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  # -O2 -g after the build type's flags: Eigen's templates need the inliner
  # (at -O1 the motor identification ran 100x slower than in the Release
  # build); frame pointers keep the stack traces whole.
  add_compile_options(-O2 -g ${BB_SANITIZER_FLAGS})
  add_link_options(${BB_SANITIZER_FLAGS})
endif()

if(BB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BB_FUZZ=ON needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++, "
                        "got ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER}")
  endif()
  # clang's -Wdouble-promotion also flags the C macro INFINITY (a float
  # constant) stored in a double, which GCC, the project's compiler, accepts:
  # only that warning is off in this build.
  list(APPEND BB_WARNINGS -Wno-double-promotion)
  # Coverage instrumentation for everything the fuzz targets link; the targets
  # themselves add -fsanitize=fuzzer (libFuzzer's main) in fuzz/CMakeLists.txt.
  add_compile_options(-fsanitize=fuzzer-no-link)
  add_subdirectory(${CMAKE_SOURCE_DIR}/fuzz ${CMAKE_BINARY_DIR}/fuzz)
endif()
