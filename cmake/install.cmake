# Installation and the SDK for plugin authors (included from the top CMakeLists.txt).
#
#   include/limber/*.h                 the public headers (block.h is the plugin ABI)
#   lib/liblimber.so, lib/liblimber.a  the engine, shared and static
#   bin/limber                         the CLI
#   lib/cmake/limber/                  find_package(limber): limber::limber (shared),
#                                      limber::limber_static, limber::block (headers only, what
#                                      a plugin needs) and limber::cli (the executable)
#   lib/pkgconfig/limber.pc            pkg-config --cflags --libs limber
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
