# libFuzzer targets, built only with -DBB_FUZZ=ON and clang:
#
#   cmake -S . -B build-fuzz -DBB_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++
#   cmake --build build-fuzz --target dsm_fuzz
#   build-fuzz/fuzz/dsm_fuzz fuzz/corpus/dsm -max_total_time=60
#
# Each fuzz/NAME_fuzz.cpp becomes the program NAME_fuzz linked with the
# library; the library itself is instrumented for coverage and built with
# AddressSanitizer and UndefinedBehaviorSanitizer so the fuzzer sees inside it.
# Seed inputs live in fuzz/corpus/NAME/.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BB_FUZZ=ON needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
set(BB_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
foreach(t ${BB_LAYER_TARGETS})
  get_target_property(type ${t} TYPE)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    target_compile_options(${t} PRIVATE ${BB_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
  endif()
endforeach()
target_link_options(balancebot_core INTERFACE -fsanitize=address,undefined)

file(GLOB BB_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(src ${BB_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${BB_WARNINGS} ${BB_FUZZ_FLAGS} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE balancebot_core)
endforeach()
