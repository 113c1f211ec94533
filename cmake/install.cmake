# Installation and the SDK for plugin authors (included from the top CMakeLists.txt).
#
#   include/limber/*.h                 the public headers (block.h is the plugin ABI)
#   lib/liblimber.so, lib/liblimber.a  the engine, shared and static
#   bin/limber                         the CLI
#   lib/cmake/limber/                  find_package(limber): limber::limber (shared),
#                                      limber::limber_static, limber::block (headers only, what
#                                      a plugin needs) and limber::cli (the executable)
#   lib/pkgconfig/limber.pc            pkg-config --cflags --libs limber
#   share/man/man1/limber*.1           the man pages, written by `limber man` from the tables
#   share/bash-completion/completions/limber   written by `limber completion bash`
#   share/limber/schemas/              the diagram schemas (installed by CMakeLists.txt)
#   share/limber/diagrams/             the example diagrams (diagrams/)
#   share/limber/examples/plugin/      the example plugin project (docs/examples/plugin)
#   share/doc/limber/                  README.md, LICENSE and docs/*.md
#
# CPack (at the end) makes a Debian package of the same tree: cpack -G DEB in the build folder
# (docs/install.md, tests/cli_package.sh).
#
# Everything is relocatable: the package files find the prefix from where they are installed,
# so `cmake --install build --prefix DIR` works for any DIR.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(LIMBER_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/limber)

install(TARGETS limber_shared limber_static limber
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/engine/include/limber
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")

# What a program linking the static library needs besides it, as file paths resolved here
# (the config file then needs none of our find modules).
set(LIMBER_STATIC_DEPS
  "$<TARGET_LINKER_FILE:SUNDIALS::cvode_shared>;$<TARGET_LINKER_FILE:SUNDIALS::arkode_shared>"
  "$<TARGET_LINKER_FILE:SUNDIALS::nvecserial_shared>"
  "$<TARGET_LINKER_FILE:SUNDIALS::sunmatrixdense_shared>"
  "$<TARGET_LINKER_FILE:SUNDIALS::sunlinsoldense_shared>"
  "$<TARGET_LINKER_FILE:SUNDIALS::sunmatrixband_shared>"
  "$<TARGET_LINKER_FILE:SUNDIALS::sunlinsolband_shared>"
  "$<TARGET_LINKER_FILE:SUNDIALS::sunmatrixsparse_shared>"
  "$<TARGET_LINKER_FILE:SUNDIALS::sunlinsolklu_shared>"
  "$<TARGET_LINKER_FILE:SUNDIALS::sunnonlinsolfixedpoint_shared>"
  "${LIBXML2_LIBRARIES}" "$<TARGET_LINKER_FILE:cjson>" "${LAPACKE_LIB}" "${LAPACK_LIBRARIES}"
  "${MATH_LIB}" "${CMAKE_DL_LIBS}")
list(JOIN LIMBER_STATIC_DEPS ";" LIMBER_STATIC_DEPS)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/limberConfig.cmake.in
  ${PROJECT_BINARY_DIR}/limberConfig.cmake.gen
  INSTALL_DESTINATION ${LIMBER_CMAKE_DIR}
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_LIBDIR CMAKE_INSTALL_BINDIR)
file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/limberConfig.cmake
     INPUT ${PROJECT_BINARY_DIR}/limberConfig.cmake.gen)
# 0.x: a minor release may change the API, so only the same minor version is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/limberConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/limberConfig.cmake
              ${PROJECT_BINARY_DIR}/limberConfigVersion.cmake
        DESTINATION ${LIMBER_CMAKE_DIR})

# pkg-config: the prefix is found from the .pc file's own folder.
file(RELATIVE_PATH LIMBER_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" LIMBER_PC_TO_PREFIX "${LIMBER_PC_TO_PREFIX}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/limber.pc.in ${PROJECT_BINARY_DIR}/limber.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/limber.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# ---- generated from the option tables: man pages and the bash completion -----------------------
# Both come from the built limber itself, so they cannot drift from its parser; the stamp stands
# for the pages, whose number follows the commands.
set(LIMBER_MAN_DIR ${PROJECT_BINARY_DIR}/man)
set(LIMBER_COMPLETION ${PROJECT_BINARY_DIR}/completion/limber)
add_custom_command(OUTPUT ${LIMBER_MAN_DIR}/stamp ${LIMBER_COMPLETION}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${LIMBER_MAN_DIR}
  COMMAND $<TARGET_FILE:limber> man --dir ${LIMBER_MAN_DIR}
  COMMAND ${CMAKE_COMMAND} -E touch ${LIMBER_MAN_DIR}/stamp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/completion
  COMMAND sh -c "\"$1\" completion bash > \"$2\"" sh $<TARGET_FILE:limber> ${LIMBER_COMPLETION}
  DEPENDS limber
  COMMENT "Writing the man pages and the bash completion from the option tables"
  VERBATIM)
add_custom_target(limber_generated_docs ALL DEPENDS ${LIMBER_MAN_DIR}/stamp ${LIMBER_COMPLETION})
install(DIRECTORY ${LIMBER_MAN_DIR}/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1
        FILES_MATCHING PATTERN "*.1")
install(FILES ${LIMBER_COMPLETION} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)

# ---- shipped data: the example diagrams, the example plugin, the documentation --------------
install(DIRECTORY ${PROJECT_SOURCE_DIR}/diagrams/ DESTINATION ${CMAKE_INSTALL_DATADIR}/limber/diagrams)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/examples/plugin/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/limber/examples/plugin)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/LICENSE
        DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}
        FILES_MATCHING PATTERN "*.md")

# ---- CPack: one Debian package with the CLI, the library and the SDK ----------------------------
# One package rather than a runtime/-dev split: limber is used as a tool and as an SDK for
# plugins alike, and the static library and headers are small. The dependencies are computed
# by dpkg-shlibdeps (dpkg-dev, part of build-essential) from what the binaries link.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME limber)
set(CPACK_PACKAGE_VENDOR "the limber developers")
set(CPACK_PACKAGE_CONTACT "the limber developers <limber@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "block-diagram simulation engine for flexible aerospace vehicles (CLI, library, SDK)")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "limber simulates, linearizes and analyses block diagrams (XML or JSON) headless: the
limber command line, the engine as a shared and a static library, the public headers with the
block-plugin ABI, a CMake package and a pkg-config file, man pages, bash completion, the
example diagrams and an example plugin project.")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)
# The SDK's headers include nothing beyond the C library; a plugin needs only a compiler.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "cmake, pkg-config, gcc")
include(CPack)
