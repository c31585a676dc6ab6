# libFuzzer targets: one file per target, fuzz/NAME_fuzz.cpp -> NAME_fuzz,
# linked with the library. Built only with -DBB_FUZZ=ON and clang
# (cmake/sanitizers.cmake); run them with scripts/fuzz.sh (docs/testing.md).
file(GLOB BB_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
set(BB_FUZZ_TARGETS "")
foreach(src ${BB_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${BB_WARNINGS})
  target_link_libraries(${name} PRIVATE balancebot_core)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  list(APPEND BB_FUZZ_TARGETS ${name})
endforeach()
# `cmake --build build-asan --target fuzzers` builds every target.
add_custom_target(fuzzers DEPENDS ${BB_FUZZ_TARGETS})
