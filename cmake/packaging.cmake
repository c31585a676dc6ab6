# Install rules and the Debian package (CPack's DEB generator): what
# scripts/package.sh builds and docs/install.md describes.
#
#   /usr/bin/balancebot
#   /usr/share/balancebot/config/seed.yaml, boards/*.yaml, examples/
#                         copies of the built-in robot and boards (the program
#                         has them compiled in and needs no file) to start a
#                         robot of one's own from, and the example inputs
#   /usr/share/doc/balancebot/   README.md, docs/, copyright (DEP-5), changelog.Debian.gz
#   /usr/share/man/man1/balancebot.1.gz, balancebot-SUB.1.gz   (help2man, from --help)
#   /usr/share/bash-completion/completions/balancebot          (balancebot bash-completion)
#   /usr/lib/python3/dist-packages/balancebot.*.so             (native builds: the Python module)
#   /lib/systemd/system/balancebot.service   the service (docs/service.md), installed
#                         disabled: the package never enables or starts it
#   /etc/balancebot/service.yaml, robot.yaml   the service's file and the seed
#                         robot, conffiles: an upgrade keeps the user's edits
#
# CPack rather than debhelper: the build is CMake's already, and CPack packages
# its install rules as they are, in the same tree, for the native and the
# cross build alike (debhelper would need a debian/ directory and
# dpkg-buildpackage driving a second configure and build of its own, and for
# armhf a cross dpkg-buildpackage with the :armhf build dependencies, which
# libyaml-cpp-dev cannot be: docs/robot-radio.md). dpkg-shlibdeps still
# computes the shared-library dependencies (CPACK_DEBIAN_PACKAGE_SHLIBDEPS).
include(GNUInstallDirs)
# Installing builds only what is installed, not the tests and benchmarks.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)

install(TARGETS balancebot RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Immediate binding, so the whole GOT is read-only after start-up (with
# relro): what Debian's hardening=+bindnow does; a link option only.
target_link_options(balancebot PRIVATE -Wl,-z,relro,-z,now)
install(FILES ${CMAKE_SOURCE_DIR}/config/seed.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/balancebot/config)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/config/boards DESTINATION ${CMAKE_INSTALL_DATADIR}/balancebot)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/balancebot/examples)
set(BB_DOC_DIR ${CMAKE_INSTALL_DATADIR}/doc/balancebot)
install(FILES ${CMAKE_SOURCE_DIR}/README.md ${CMAKE_SOURCE_DIR}/packaging/copyright DESTINATION ${BB_DOC_DIR})
# The documents beside README.md as in the source tree, so its links work;
# the .md.in templates are sources of generated pages, not documents.
install(DIRECTORY ${CMAKE_SOURCE_DIR}/docs DESTINATION ${BB_DOC_DIR} FILES_MATCHING PATTERN "*.md" PATTERN "*.png" PATTERN "*.svg")

# Man pages and bash completion, generated from the program itself (the
# hidden `balancebot bash-completion` and help2man over each subcommand's
# --help), run through the cross-build's emulator where there is one.
find_program(BB_HELP2MAN help2man)
find_program(BB_GZIP gzip REQUIRED)
set(BB_MAN_DIR ${CMAKE_BINARY_DIR}/package-files/man)
set(BB_COMPLETION ${CMAKE_BINARY_DIR}/package-files/completion/balancebot)
set(BB_CHANGELOG ${CMAKE_BINARY_DIR}/package-files/changelog.Debian.gz)
string(REPLACE ";" " " BB_EMULATOR "${CMAKE_CROSSCOMPILING_EMULATOR}")
add_custom_target(package-files
  COMMAND ${CMAKE_COMMAND} -E env BB_EMULATOR=${BB_EMULATOR}
          bash ${CMAKE_SOURCE_DIR}/scripts/gen-package-files.sh $<TARGET_FILE:balancebot> ${CMAKE_BINARY_DIR}/package-files
          ${CMAKE_SOURCE_DIR}/packaging/changelog
  DEPENDS balancebot ${CMAKE_SOURCE_DIR}/scripts/gen-package-files.sh ${CMAKE_SOURCE_DIR}/packaging/changelog
  COMMENT "Man pages, bash completion and changelog.Debian.gz for the package" VERBATIM)
install(DIRECTORY ${BB_MAN_DIR}/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 FILES_MATCHING PATTERN "*.1.gz")
install(FILES ${BB_COMPLETION} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
install(FILES ${BB_CHANGELOG} DESTINATION ${BB_DOC_DIR})

set(BB_PACKAGE_DEPENDS "")
if(BB_PYTHON_MODULE)
  # Debian's python3 finds modules in /usr/lib/python3/dist-packages; the
  # module is built for one Python version (its file name says which), and
  # imports NumPy for its arrays (pybind11's array_t).
  install(TARGETS balancebot_python LIBRARY DESTINATION lib/python3/dist-packages)
  target_link_options(balancebot_python PRIVATE -Wl,-z,relro,-z,now)
  math(EXPR BB_PY_NEXT "${BB_PYTHON3_VERSION_MINOR} + 1")
  set(BB_PACKAGE_DEPENDS
      "python3 (>= ${BB_PYTHON3_VERSION_MAJOR}.${BB_PYTHON3_VERSION_MINOR}~), python3 (<< ${BB_PYTHON3_VERSION_MAJOR}.${BB_PY_NEXT}), python3-numpy")
endif()

# Stripped binaries without the compiler's .comment section, as dh_strip
# leaves them (CPACK_STRIP_FILES strips at install time, before this runs).
install(CODE "set(bb_objcopy \"${CMAKE_OBJCOPY}\")")
install(CODE [[
  file(GLOB bb_elves "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/bin/balancebot"
       "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/lib/python3/dist-packages/*.so")
  foreach(f ${bb_elves})
    execute_process(COMMAND "${bb_objcopy}" --remove-section=.comment "${f}" COMMAND_ERROR_IS_FATAL ANY)
  endforeach()
]])
# The service: the unit where Debian 12's packages put theirs (its systemd
# package's systemdsystemunitdir: /lib, not /usr/lib, before the /usr merge
# of Debian 13), and its configuration in /etc/balancebot as conffiles
# (listed in the control archive: CPack marks none by itself). No
# maintainer script enables or starts the unit.
set(BB_SYSTEMD_UNIT_DIR /lib/systemd/system CACHE STRING "Where the package installs balancebot.service")
install(FILES ${CMAKE_SOURCE_DIR}/packaging/balancebot.service DESTINATION ${BB_SYSTEMD_UNIT_DIR})
install(FILES ${CMAKE_SOURCE_DIR}/packaging/service.yaml DESTINATION /etc/balancebot)
install(FILES ${CMAKE_SOURCE_DIR}/config/seed.yaml DESTINATION /etc/balancebot RENAME robot.yaml)
set(BB_CONFFILES ${CMAKE_BINARY_DIR}/package-files/control/conffiles)
file(WRITE ${BB_CONFFILES} "/etc/balancebot/robot.yaml\n/etc/balancebot/service.yaml\n")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${BB_CONFFILES})

install(FILES ${CMAKE_SOURCE_DIR}/packaging/lintian-overrides DESTINATION ${CMAKE_INSTALL_DATADIR}/lintian/overrides
        RENAME balancebot)

set(BB_PACKAGE_MAINTAINER "balancebot maintainers <maintainers@balancebot.invalid>" CACHE STRING
    "Maintainer field of the Debian package")
set(BB_PACKAGE_REVISION 1 CACHE STRING "Debian revision of the package (VERSION-REVISION)")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME balancebot)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_CONTACT "${BB_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${BB_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_RELEASE ${BB_PACKAGE_REVISION})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "design, simulate and run two-wheeled self-balancing robots")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "balancebot takes a two-wheeled self-balancing robot from measured parameters
to a robot that balances, drives and follows paths: motor and inertia
identification, the linear model with PID and LQR controllers, a nonlinear
simulator with faults, the 100 Hz control loop on a BeagleBone Blue through
the standard Linux interfaces, sweeps, and HTML reports of every run.")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "${BB_PACKAGE_DEPENDS}")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_STRIP_FILES ON)
if(CMAKE_CROSSCOMPILING)
  # dpkg --print-architecture would name the build machine's.
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE armhf)
endif()
include(CPack)
