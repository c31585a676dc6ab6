cmake_minimum_required(VERSION 3.25)
project(balancebot VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)

# Warnings are errors, everywhere in the project.
set(BB_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wnull-dereference
    -Wdouble-promotion -Wformat=2 -Werror)
include(cmake/sanitizers.cmake)  # BB_SANITIZE, BB_FUZZ: docs/testing.md

# Layout: library code under src/balancebot/<layer>/, each foo.cpp with its
# foo_test.cpp (GoogleTest) and optionally foo_bench.cpp (Google Benchmark)
# beside it. New files are picked up without editing this file.
file(GLOB_RECURSE BB_ALL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.cpp)
set(BB_LIB_SOURCES ${BB_ALL_SOURCES})
list(FILTER BB_LIB_SOURCES EXCLUDE REGEX "_(test|bench)\\.cpp$")
set(BB_TEST_SOURCES ${BB_ALL_SOURCES})
list(FILTER BB_TEST_SOURCES INCLUDE REGEX "_test\\.cpp$")
set(BB_BENCH_SOURCES ${BB_ALL_SOURCES})
list(FILTER BB_BENCH_SOURCES INCLUDE REGEX "_bench\\.cpp$")

add_library(balancebot_core STATIC ${BB_LIB_SOURCES})
target_include_directories(balancebot_core PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_compile_options(balancebot_core PRIVATE ${BB_WARNINGS})
target_compile_definitions(balancebot_core PUBLIC
  BB_SOURCE_DIR="${CMAKE_SOURCE_DIR}" BB_VERSION="${PROJECT_VERSION}")
target_link_libraries(balancebot_core PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json
  Threads::Threads)

# The HTML report's web files (web/report/: template, script, style, and the
# uPlot library that `npm ci` installs there) are compiled into the library so
# the program writes reports without the source tree.
set(BB_WEB_DIR ${CMAKE_SOURCE_DIR}/web/report)
set(BB_WEB_FILES template.html report.js report.css
    node_modules/uplot/dist/uPlot.iife.min.js node_modules/uplot/dist/uPlot.min.css)
if(NOT EXISTS ${BB_WEB_DIR}/node_modules/uplot/dist/uPlot.iife.min.js)
  find_program(NPM_PROGRAM npm)
  if(NPM_PROGRAM)
    message(STATUS "web/report/node_modules missing: running npm ci")
    execute_process(COMMAND ${NPM_PROGRAM} ci --no-audit --no-fund WORKING_DIRECTORY ${BB_WEB_DIR})
  endif()
  if(NOT EXISTS ${BB_WEB_DIR}/node_modules/uplot/dist/uPlot.iife.min.js)
    message(FATAL_ERROR "web/report/node_modules/uplot is missing: run scripts/install-deps.sh (npm ci in web/report)")
  endif()
endif()
list(TRANSFORM BB_WEB_FILES PREPEND ${BB_WEB_DIR}/ OUTPUT_VARIABLE BB_WEB_PATHS)
string(REPLACE ";" "|" BB_WEB_FILES_ARG "${BB_WEB_FILES}")
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/generated/embedded_files.cpp
  COMMAND ${CMAKE_COMMAND} -DDIR=${BB_WEB_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/embedded_files.cpp
          -DFILES=${BB_WEB_FILES_ARG} -P ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${BB_WEB_PATHS} ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the report's web files" VERBATIM)
target_sources(balancebot_core PRIVATE ${CMAKE_BINARY_DIR}/generated/embedded_files.cpp)

# The command-line program: build/balancebot
file(GLOB BB_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/*.cpp)
add_executable(balancebot ${BB_APP_SOURCES})
target_compile_options(balancebot PRIVATE ${BB_WARNINGS})
target_link_libraries(balancebot PRIVATE balancebot_core CLI11::CLI11)
set_target_properties(balancebot PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

enable_testing()
include(GoogleTest)
add_executable(balancebot_tests ${BB_TEST_SOURCES})
target_compile_options(balancebot_tests PRIVATE ${BB_WARNINGS})
target_link_libraries(balancebot_tests PRIVATE balancebot_core GTest::gtest_main GTest::gmock)
target_compile_definitions(balancebot_tests PRIVATE BB_BINARY="$<TARGET_FILE:balancebot>")
add_dependencies(balancebot_tests balancebot)
gtest_discover_tests(balancebot_tests WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60)

# Extra test scripts (command-line, browser, npm) live in tests/*.sh and are
# registered here; each exits non-zero on failure.
file(GLOB BB_SCRIPT_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*_test.sh)
foreach(script ${BB_SCRIPT_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME script.${name} COMMAND bash ${script} $<TARGET_FILE:balancebot>
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
endforeach()

if(BB_BENCH_SOURCES)
  add_executable(balancebot_bench ${BB_BENCH_SOURCES})
  target_compile_options(balancebot_bench PRIVATE ${BB_WARNINGS})
  target_link_libraries(balancebot_bench PRIVATE balancebot_core benchmark::benchmark_main)
  add_custom_target(bench COMMAND balancebot_bench --benchmark_min_time=0.2
                    DEPENDS balancebot_bench USES_TERMINAL)
endif()
