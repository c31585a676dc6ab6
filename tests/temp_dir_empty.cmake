# The unit tests leave nothing in their temporary folder. ctest runs every
# unit test (gtest_discover_tests in CMakeLists.txt) with TMPDIR set to
# build/unit-tmp/: the test unit_tmp.fresh (fixture setup, MODE=fresh) empties
# it first, and unit_tmp.left_empty (fixture cleanup, MODE=check), run after
# the last of them, fails and names what is still there: a file or folder that
# a test made and did not remove (bb::ScopedTempDir and bb::test_temp_dir() of
# src/balancebot/core/test_temp_dir.hpp remove theirs, also when the test fails).
#
#   cmake -DDIR=build/unit-tmp -DMODE=fresh|check -P tests/temp_dir_empty.cmake
if(NOT DIR OR NOT MODE)
  message(FATAL_ERROR "usage: cmake -DDIR=FOLDER -DMODE=fresh|check -P temp_dir_empty.cmake")
endif()
if(MODE STREQUAL "fresh")
  file(REMOVE_RECURSE ${DIR})
  file(MAKE_DIRECTORY ${DIR})
elseif(MODE STREQUAL "check")
  file(GLOB left RELATIVE ${DIR} LIST_DIRECTORIES true ${DIR}/* ${DIR}/.*)
  list(LENGTH left n)
  if(n GREATER 0)
    list(SUBLIST left 0 20 shown)
    list(JOIN shown "\n  " shown)
    message(FATAL_ERROR "the unit tests left ${n} file(s) or folder(s) in ${DIR} (their TMPDIR):\n  ${shown}")
  endif()
  message(STATUS "the unit tests left ${DIR} empty")
else()
  message(FATAL_ERROR "temp_dir_empty.cmake: MODE must be fresh or check, not ${MODE}")
endif()
