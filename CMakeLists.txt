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

# A static library's objects need not wait for the libraries it links: they
# compile in parallel with them, and only the programs' links wait.
set(CMAKE_OPTIMIZE_DEPENDENCIES ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
# Boost.Beast/Asio (header-only) for the live server (src/balancebot/live/).
find_package(Boost 1.74 REQUIRED)
# GPIO character device (robot backend: IMU data-ready, motor direction, buttons)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
# zstd for the MCAP files' compressed chunks (src/balancebot/io/mcap_*.cpp)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

# Warnings are errors, everywhere in the project.
set(BB_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wnull-dereference
    -Wdouble-promotion -Wformat=2 -Werror)
include(cmake/sanitizers.cmake)  # BB_SANITIZE, BB_FUZZ: docs/testing.md

# Layout: library code under src/balancebot/<layer>/, each foo.cpp with its
# foo_test.cpp (GoogleTest) and optionally foo_bench.cpp (Google Benchmark)
# beside it. New files are picked up without editing this file.
#
# One static library per layer (docs/architecture.md). A layer sees only its
# own headers and those of the layers it declares below: each layer's headers
# are reached through build/layers/<layer>/balancebot/<layer> (a link to
# src/balancebot/<layer>), and a target's include path holds only its own and
# its dependencies' roots. An #include against the layering does not compile —
# in the layer's library, its tests and its benchmarks alike.
# The Python module (python/) is built in the native Release-type trees, not in
# the sanitizer, fuzz or cross builds; where it is, the layers' libraries are
# compiled position-independent to link into it (cmake/layers.cmake), and only
# there, so the other trees' objects stay as they were.
option(BB_PYTHON "Build the Python module (python/, pybind11)" ON)
if(BB_PYTHON AND NOT CMAKE_CROSSCOMPILING AND NOT BB_SANITIZE AND NOT BB_FUZZ)
  set(BB_PYTHON_MODULE ON)
else()
  set(BB_PYTHON_MODULE OFF)
endif()
include(cmake/layers.cmake)
bb_layer(core      DEPS LIBS Eigen3::Eigen)
bb_layer(hal       DEPS core)
bb_layer(params    DEPS core LIBS yaml-cpp)
bb_layer(model     DEPS core)
bb_layer(estimation DEPS core hal model)
bb_layer(planning  DEPS core estimation)
bb_layer(control   DEPS core hal model estimation planning)
bb_layer(io        DEPS core LIBS nlohmann_json::nlohmann_json Threads::Threads PkgConfig::ZSTD)
bb_layer(analysis  DEPS core model estimation io)
bb_layer(sim       DEPS core hal model)
bb_layer(runtime   DEPS core hal control planning estimation io LIBS nlohmann_json::nlohmann_json)
bb_layer(missions  DEPS core hal params model estimation planning control io analysis runtime LIBS yaml-cpp nlohmann_json::nlohmann_json)
bb_layer(config    DEPS core params model control estimation planning runtime sim LIBS yaml-cpp)
bb_layer(report    DEPS core io config control analysis LIBS yaml-cpp)
bb_layer(live      DEPS core hal io LIBS Boost::headers Threads::Threads nlohmann_json::nlohmann_json)
bb_layer(station   DEPS core hal model estimation planning control io runtime config live LIBS Threads::Threads nlohmann_json::nlohmann_json)
bb_layer(scenarios DEPS core hal model estimation planning control io analysis sim runtime missions config)
bb_layer(robot     DEPS core hal params LIBS Threads::Threads yaml-cpp PkgConfig::GPIOD)
bb_layer(pil       DEPS core hal model sim robot config)
# Monte Carlo and grid sweeps over simulated runs (balancebot sweep, docs/sweeps.md).
bb_layer(sweep     DEPS core hal model estimation planning control io analysis sim runtime missions config scenarios)
bb_layer(onboard   DEPS core hal model estimation planning control io analysis sim runtime missions config robot pil station live)
# Tests and benchmarks of a layer may use the layers above it only where said here.
bb_layer_tests(sim EXTRA config SEPARATE mujoco_compare_test.cpp mujoco_model.hpp mujoco_bench.cpp)
bb_layer_tests(control EXTRA io)
bb_layer_checks()
add_library(balancebot_core INTERFACE)
target_link_libraries(balancebot_core INTERFACE ${BB_LAYER_TARGETS})
target_compile_definitions(balancebot_core INTERFACE BB_VERSION="${PROJECT_VERSION}")

# The HTML report's web files (web/report/: template, script, style, and the
# uPlot library that `npm ci` installs there) are compiled into the library so
# the program writes reports without the source tree.
set(BB_WEB_DIR ${CMAKE_SOURCE_DIR}/web/report)
set(BB_WEB_FILES template.html report.js report.css sweep_template.html sweep.js design_template.html design.js plot_export.js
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
target_sources(bb_io PRIVATE ${CMAKE_BINARY_DIR}/generated/embedded_files.cpp)

# The Foxglove JSON schemas of the MCAP export (src/balancebot/io/foxglove/,
# copies of the npm package @foxglove/schemas made by scripts/foxglove-schemas.mjs
# and checked against it by tests/foxglove_schemas_test.sh), embedded the same way.
set(BB_FOXGLOVE_DIR ${CMAKE_SOURCE_DIR}/src/balancebot/io/foxglove)
set(BB_FOXGLOVE_FILES PoseInFrame.json FrameTransform.json Log.json)
list(TRANSFORM BB_FOXGLOVE_FILES PREPEND ${BB_FOXGLOVE_DIR}/ OUTPUT_VARIABLE BB_FOXGLOVE_PATHS)
string(REPLACE ";" "|" BB_FOXGLOVE_FILES_ARG "${BB_FOXGLOVE_FILES}")
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/generated/foxglove_schemas.cpp
  COMMAND ${CMAKE_COMMAND} -DDIR=${BB_FOXGLOVE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/foxglove_schemas.cpp
          -DFILES=${BB_FOXGLOVE_FILES_ARG} -DHEADER=balancebot/io/foxglove_schemas.hpp
          -DNAMESPACE=bb -DFUNCTION=foxglove_schema_file -P ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${BB_FOXGLOVE_PATHS} ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the Foxglove JSON schemas" VERBATIM)
target_sources(bb_io PRIVATE ${CMAKE_BINARY_DIR}/generated/foxglove_schemas.cpp)

# The live server's built-in page (web/live/), embedded the same way; it
# serves the report's embedded uPlot rather than a second copy.
set(BB_LIVE_WEB_DIR ${CMAKE_SOURCE_DIR}/web/live)
set(BB_LIVE_WEB_FILES index.html live.js live.css)
list(TRANSFORM BB_LIVE_WEB_FILES PREPEND ${BB_LIVE_WEB_DIR}/ OUTPUT_VARIABLE BB_LIVE_WEB_PATHS)
string(REPLACE ";" "|" BB_LIVE_WEB_FILES_ARG "${BB_LIVE_WEB_FILES}")
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/generated/live_embedded_files.cpp
  COMMAND ${CMAKE_COMMAND} -DDIR=${BB_LIVE_WEB_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/live_embedded_files.cpp
          -DFILES=${BB_LIVE_WEB_FILES_ARG} -DHEADER=balancebot/live/live_embedded_files.hpp
          -DNAMESPACE=bb::live -DFUNCTION=live_embedded_file -P ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${BB_LIVE_WEB_PATHS} ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the live page's web files" VERBATIM)
target_sources(bb_live PRIVATE ${CMAKE_BINARY_DIR}/generated/live_embedded_files.cpp)

# A stand-alone live server with a synthetic stream, for the protocol test and
# docs/live.md's worked example (tools/live_demo.cpp).
add_executable(balancebot_live_demo ${CMAKE_SOURCE_DIR}/tools/live_demo.cpp)
target_compile_options(balancebot_live_demo PRIVATE ${BB_WARNINGS})
target_link_libraries(balancebot_live_demo PRIVATE balancebot_core CLI11::CLI11)
set_target_properties(balancebot_live_demo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The fault matrix of docs/safety.md (tools/fault_matrix.cpp; scripts/fault-matrix.py
# tabulates its output, tests/fault_matrix_test.sh checks the document).
add_executable(balancebot_fault_matrix ${CMAKE_SOURCE_DIR}/tools/fault_matrix.cpp)
target_compile_options(balancebot_fault_matrix PRIVATE ${BB_WARNINGS})
target_link_libraries(balancebot_fault_matrix PRIVATE balancebot_core)
set_target_properties(balancebot_fault_matrix PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The command-line program: build/balancebot
file(GLOB BB_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/*.cpp)
bb_unity_sources(BB_APP_BATCHES balancebot ${BB_APP_SOURCES})
add_executable(balancebot ${BB_APP_BATCHES})
target_compile_options(balancebot PRIVATE ${BB_WARNINGS})
target_link_libraries(balancebot PRIVATE balancebot_core CLI11::CLI11)
set_target_properties(balancebot PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

enable_testing()
include(GoogleTest)
add_executable(balancebot_tests ${BB_TEST_OBJECTS})
target_link_libraries(balancebot_tests PRIVATE balancebot_core GTest::gtest_main GTest::gmock)
add_dependencies(balancebot_tests balancebot balancebot_live_demo balancebot_fault_matrix)
# CPU slots (scripts/test.sh passes build/ctest-resources.json, two slots per
# core, to ctest, and runs at most 2 x cores tests at a time): a test that
# keeps a core busy holds two (BB_FULL_CPU); the halves of the report's browser
# test, whose processes use about half a core (measured with `perf stat -e
# task-clock`: 27 s of CPU in 44 s), and the command-line tests that mostly
# wait on the wall clock (paced loops, pseudo-terminals, motion-capture
# streams, the service's button script; run_mocap_test: 3.3 s of CPU in 53 s) hold one, so they run beside
# the others instead of taking a core's turn. They hold one, not none: with
# none, up to eight tests at a time, the paced ones missed their timing bounds
# (live_browser_test, robot_radio_test, run_mocap_test). live_browser_test
# (23 s of CPU in 52 s) holds two: it drives a paced loop through the browser.
# Without the file ctest ignores the slots and -jN alone counts.
cmake_host_system_information(RESULT BB_CORES QUERY NUMBER_OF_LOGICAL_CORES)
math(EXPR BB_SLOTS "2 * ${BB_CORES}")
file(WRITE ${CMAKE_BINARY_DIR}/ctest-resources.json
     "{\"version\": {\"major\": 1, \"minor\": 0}, \"local\": [{\"cpus\": [{\"id\": \"0\", \"slots\": ${BB_SLOTS}}]}]}\n")
set(BB_FULL_CPU "cpus:2")
set(BB_WALL_CLOCK_TESTS run_mocap_test live_protocol_test mocap_replay_test robot_radio_test
    progress_pty_test telemetry_crash_test service_pil_test)
# Seconds each of the longest tests takes (a fresh clone has no timing
# history): ctest starts the costliest first, so the longest do not start last.
set(BB_TEST_COSTS script.run_mocap_test=53 script.live_browser_test=52 script.report_browser_test.1=44
    script.report_browser_test.2=40 script.mcap_test=16 script.live_protocol_test=15 script.help_examples_test=14
    docs.model=16 script.run_pil_test=13 docs.commands=12 script.recovery_bound_test=12 script.mocap_replay_test=10
    script.robot_radio_test=10 script.service_pil_test=35)
gtest_discover_tests(balancebot_tests WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     PROPERTIES RESOURCE_GROUPS "${BB_FULL_CPU}")
# The unit tests' temporary files go to build/unit-tmp/ (their TMPDIR, and
# TEST_TMPDIR, which GoogleTest's TempDir() reads), which is emptied before
# them and must be empty after the last of them (tests/temp_dir_empty.cmake): a
# test that leaves a file behind fails the suite. Set on the discovered tests
# (balancebot_tests_TESTS, their names) by a file ctest reads after the
# discovery's: PROPERTIES above cannot carry a list such as two variables.
set(BB_UNIT_TMP ${CMAKE_BINARY_DIR}/unit-tmp)
file(WRITE ${CMAKE_BINARY_DIR}/unit_tmp_properties.cmake
     "if(balancebot_tests_TESTS)\n"
     "  set_tests_properties(\${balancebot_tests_TESTS} PROPERTIES FIXTURES_REQUIRED unit_tmp\n"
     "                       ENVIRONMENT \"TMPDIR=${BB_UNIT_TMP};TEST_TMPDIR=${BB_UNIT_TMP}\")\n"
     "endif()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_BINARY_DIR}/unit_tmp_properties.cmake)
add_test(NAME unit_tmp.fresh COMMAND ${CMAKE_COMMAND} -DDIR=${BB_UNIT_TMP} -DMODE=fresh
                                     -P ${CMAKE_SOURCE_DIR}/tests/temp_dir_empty.cmake)
add_test(NAME unit_tmp.left_empty COMMAND ${CMAKE_COMMAND} -DDIR=${BB_UNIT_TMP} -DMODE=check
                                          -P ${CMAKE_SOURCE_DIR}/tests/temp_dir_empty.cmake)
set_tests_properties(unit_tmp.fresh PROPERTIES FIXTURES_SETUP unit_tmp)
set_tests_properties(unit_tmp.left_empty PROPERTIES FIXTURES_CLEANUP unit_tmp)

# The simulated plant checked against MuJoCo, a physics engine written
# elsewhere (src/balancebot/sim/mujoco_compare_test.cpp, docs/mujoco.md): a
# test program of its own, so that only it links libmujoco (Debian's
# libmujoco-dev; found directly: its CMake package wants OpenGL and an include
# directory Debian does not ship). Native trees only, as the Python module:
# not the cross (no armhf MuJoCo), sanitizer or fuzz builds.
if(NOT CMAKE_CROSSCOMPILING AND NOT BB_SANITIZE AND NOT BB_FUZZ)
  find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
  find_library(MUJOCO_LIBRARY mujoco REQUIRED)
  add_executable(mujoco_compare_tests ${CMAKE_SOURCE_DIR}/src/balancebot/sim/mujoco_compare_test.cpp)
  target_compile_options(mujoco_compare_tests PRIVATE ${BB_WARNINGS})
  target_include_directories(mujoco_compare_tests SYSTEM PRIVATE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(mujoco_compare_tests PRIVATE bb_sim bb_config ${MUJOCO_LIBRARY} GTest::gtest_main)
  gtest_discover_tests(mujoco_compare_tests TEST_PREFIX mujoco. WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                       DISCOVERY_TIMEOUT 60 PROPERTIES RESOURCE_GROUPS "${BB_FULL_CPU}")
  # MuJoCo's bare loop over 300 simulated seconds (src/balancebot/sim/mujoco_bench.cpp):
  # the yardstick of a run's end-to-end cost (docs/simulator.md); the bench
  # target runs it after balancebot_bench, and ctest once (bench.mujoco_runs).
  add_executable(mujoco_bench ${CMAKE_SOURCE_DIR}/src/balancebot/sim/mujoco_bench.cpp)
  target_compile_options(mujoco_bench PRIVATE ${BB_WARNINGS})
  target_include_directories(mujoco_bench SYSTEM PRIVATE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(mujoco_bench PRIVATE bb_sim bb_config ${MUJOCO_LIBRARY} benchmark::benchmark_main)
  target_compile_definitions(mujoco_bench PRIVATE BB_BINARY="$<TARGET_FILE:balancebot>")
  add_dependencies(mujoco_bench balancebot)
endif()

# Extra test scripts (command-line, browser, npm) live in tests/*.sh and are
# registered here; each exits non-zero on failure.
# Their python3 (the checks inside the scripts, the documents' examples) is
# Debian's /usr/bin/python3 where there is one, first on the tests' PATH: it
# starts in about 40 ms, where a version manager's shim found first on PATH
# can take most of a second per start, and the scripts start python3 several
# hundred times.
find_program(BB_TEST_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT BB_TEST_PYTHON)
  find_program(BB_TEST_PYTHON python3 REQUIRED)
endif()
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/test-bin)
file(CREATE_LINK ${BB_TEST_PYTHON} ${CMAKE_BINARY_DIR}/test-bin/python3 SYMBOLIC)
set(BB_TEST_ENV_PATH "PATH=path_list_prepend:${CMAKE_BINARY_DIR}/test-bin")
file(GLOB BB_SCRIPT_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*_test.sh)
list(REMOVE_ITEM BB_SCRIPT_TESTS ${CMAKE_SOURCE_DIR}/tests/docs_examples_test.sh ${CMAKE_SOURCE_DIR}/tests/report_browser_test.sh)
# bb_script_test(NAME SLOTS SCRIPT ARG...): a test that runs bash SCRIPT with
# the built program and ARGs, on the tests' PATH, holding SLOTS CPU slots.
function(bb_script_test name slots script)
  add_test(NAME ${name} COMMAND bash ${script} $<TARGET_FILE:balancebot> ${ARGN} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT_MODIFICATION "${BB_TEST_ENV_PATH}" RESOURCE_GROUPS "${slots}")
endfunction()
# The report's browser test in its two halves (each its own browser session, half a core).
foreach(part 1 2)
  bb_script_test(script.report_browser_test.${part} "cpus:1" ${CMAKE_SOURCE_DIR}/tests/report_browser_test.sh ${part})
endforeach()
foreach(script ${BB_SCRIPT_TESTS})
  get_filename_component(name ${script} NAME_WE)
  if(name IN_LIST BB_WALL_CLOCK_TESTS)
    bb_script_test(script.${name} "cpus:1" ${script})
  else()
    bb_script_test(script.${name} "${BB_FULL_CPU}" ${script})
  endif()
endforeach()
# The documents' examples (tests/docs_examples_test.sh): one test per document
# that has a console block, so they run in parallel with the rest.
file(GLOB BB_DOCS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/docs/*.md)
foreach(doc ${CMAKE_SOURCE_DIR}/README.md ${BB_DOCS})
  file(STRINGS ${doc} console REGEX "^```console")
  if(NOT console)
    continue()
  endif()
  file(RELATIVE_PATH rel ${CMAKE_SOURCE_DIR} ${doc})
  get_filename_component(name ${doc} NAME_WE)
  bb_script_test(docs.${name} "${BB_FULL_CPU}" ${CMAKE_SOURCE_DIR}/tests/docs_examples_test.sh ${rel})
endforeach()
# Slow tests (label slow): scripts/test.sh runs them only with --full; a plain
# ctest runs them too. The package test builds and unpacks the Debian package.
set_tests_properties(script.package_test PROPERTIES LABELS slow)
foreach(entry ${BB_TEST_COSTS})
  string(REPLACE "=" ";" pair ${entry})
  list(GET pair 0 test)
  list(GET pair 1 cost)
  set_tests_properties(${test} PROPERTIES COST ${cost})
endforeach()

# The Python module: build/python/balancebot*.so and its pytest tests (docs/python.md).
if(BB_PYTHON_MODULE)
  add_subdirectory(${CMAKE_SOURCE_DIR}/python ${CMAKE_BINARY_DIR}/python-build)
endif()

# Install rules and the Debian package (scripts/package.sh, docs/install.md).
if(NOT BB_SANITIZE AND NOT BB_FUZZ)
  include(cmake/packaging.cmake)
endif()

if(BB_BENCH_OBJECTS)
  add_executable(balancebot_bench ${BB_BENCH_OBJECTS})
  target_link_libraries(balancebot_bench PRIVATE balancebot_core benchmark::benchmark_main)
  if(TARGET mujoco_bench)
    add_custom_target(bench COMMAND balancebot_bench --benchmark_min_time=0.2 COMMAND mujoco_bench
                      DEPENDS balancebot_bench mujoco_bench USES_TERMINAL)
    # The end-to-end run and (for its ratio) the lightest bare loop, once each.
    add_test(NAME bench.mujoco_runs COMMAND mujoco_bench --benchmark_filter=EndToEnd --benchmark_min_time=0)
    set_tests_properties(bench.mujoco_runs PROPERTIES RESOURCE_GROUPS "${BB_FULL_CPU}")
  else()
    add_custom_target(bench COMMAND balancebot_bench --benchmark_min_time=0.2
                      DEPENDS balancebot_bench USES_TERMINAL)
  endif()
  # Every benchmark once (one iteration each, about 3 s): one that throws or
  # aborts fails the suite. The figures come from the bench target, not here.
  add_test(NAME bench.each_runs COMMAND balancebot_bench --benchmark_min_time=0)
  set_tests_properties(bench.each_runs PROPERTIES RESOURCE_GROUPS "${BB_FULL_CPU}")
endif()
