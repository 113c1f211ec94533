cmake_minimum_required(VERSION 3.25)
project(limber VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(LIMBER_WERROR "Treat warnings as errors" ON)
option(LIMBER_TESTS "Build the test suite" ON)
option(LIMBER_FUZZ "Build the libFuzzer targets of fuzz/ (clang; the asan-clang and fuzz presets)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(LIMBER_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes
    -Wmissing-prototypes -Wvla)
if(LIMBER_WERROR)
  list(APPEND LIMBER_WARNINGS -Werror)
endif()

# ---- dependencies: Debian 12 packages (tools/deps installs them) ----
# SUNDIALS' KLU module (bdf's sparse linear solver) links SuiteSparse's KLU: libsuitesparse-dev.
find_package(SUNDIALS 6 REQUIRED CONFIG)
find_package(LibXml2 REQUIRED)
find_package(cJSON REQUIRED CONFIG)
find_package(LAPACK REQUIRED)
find_library(LAPACKE_LIB lapacke REQUIRED)
find_path(LAPACKE_INCLUDE lapacke.h REQUIRED)
find_library(MATH_LIB m)

# ---- the engine library (engine + solver + built-in blocks) ----
file(GLOB LIMBER_SOURCES CONFIGURE_DEPENDS
  engine/core/*.c engine/expr/*.c engine/io/*.c engine/lti/*.c engine/mc/*.c engine/plugin/*.c
  solver/*.c blocks/core/*.c blocks/aero/*.c blocks/control/*.c)

add_library(limber_obj OBJECT ${LIMBER_SOURCES})
target_include_directories(limber_obj PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/engine/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_include_directories(limber_obj PRIVATE ${LAPACKE_INCLUDE})
target_compile_options(limber_obj PRIVATE ${LIMBER_WARNINGS})
target_compile_definitions(limber_obj PRIVATE _POSIX_C_SOURCE=200809L)
# The fixed-step stage loops (axpy over every state, four times a step) are the hot path of
# rk4: let GCC vectorize them in every build type that optimizes (at -O2 its "very cheap" cost
# model refuses loops of unknown length). Measured in bench_chain (docs/benchmarks.md).
if(NOT CMAKE_BUILD_TYPE STREQUAL "Debug" AND CMAKE_C_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(solver/fixed.c PROPERTIES COMPILE_OPTIONS "-ftree-vectorize;-fvect-cost-model=dynamic")
endif()
target_link_libraries(limber_obj PUBLIC
  SUNDIALS::cvode_shared SUNDIALS::arkode_shared
  SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
  SUNDIALS::sunmatrixband_shared SUNDIALS::sunlinsolband_shared
  SUNDIALS::sunmatrixsparse_shared SUNDIALS::sunlinsolklu_shared
  SUNDIALS::sunnonlinsolfixedpoint_shared
  LibXml2::LibXml2 cjson ${LAPACKE_LIB} LAPACK::LAPACK ${MATH_LIB} ${CMAKE_DL_LIBS})

add_library(limber_static STATIC $<TARGET_OBJECTS:limber_obj>)
target_link_libraries(limber_static PUBLIC limber_obj)
set_target_properties(limber_static PROPERTIES OUTPUT_NAME limber)

# The same objects as a shared library for programs and SDK users (liblimber.so). It exports
# only the public lb_* API (cmake/limber.map); the static library and the tests are unaffected.
add_library(limber_shared SHARED $<TARGET_OBJECTS:limber_obj>)
target_link_libraries(limber_shared PRIVATE
  SUNDIALS::cvode_shared SUNDIALS::arkode_shared
  SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
  SUNDIALS::sunmatrixband_shared SUNDIALS::sunlinsolband_shared
  SUNDIALS::sunmatrixsparse_shared SUNDIALS::sunlinsolklu_shared
  SUNDIALS::sunnonlinsolfixedpoint_shared
  LibXml2::LibXml2 cjson ${LAPACKE_LIB} LAPACK::LAPACK ${MATH_LIB} ${CMAKE_DL_LIBS})
target_include_directories(limber_shared INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/engine/include>)
target_link_options(limber_shared PRIVATE
  -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/cmake/limber.map)
# clang links its sanitizer runtimes into executables only: a sanitized liblimber.so leaves
# those symbols to the program that loads it.
if(NOT (CMAKE_C_COMPILER_ID MATCHES "Clang" AND CMAKE_C_FLAGS MATCHES "-fsanitize"))
  target_link_options(limber_shared PRIVATE -Wl,--no-undefined)
endif()
set_target_properties(limber_shared PROPERTIES OUTPUT_NAME limber VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/limber.map)

# ---- the CLI ----
file(GLOB LIMBER_CLI_SOURCES CONFIGURE_DEPENDS tools/*.c)
# The script and style of limber animate's pages are kept as the JavaScript and CSS files they
# are (tools/anim/) and built into the program as char arrays by cmake/embed.c.
add_executable(limber_embed cmake/embed.c)
set(LIMBER_ANIM_FILES css=style.css js_player=player.js js_bending=bending.js js_flight=flight.js)
set(LIMBER_ANIM_ARGS)
set(LIMBER_ANIM_DEPENDS)
foreach(pair ${LIMBER_ANIM_FILES})
  string(REPLACE "=" ";" parts ${pair})
  list(GET parts 0 anim_name)
  list(GET parts 1 anim_file)
  list(APPEND LIMBER_ANIM_ARGS anim_${anim_name}=${CMAKE_CURRENT_SOURCE_DIR}/tools/anim/${anim_file})
  list(APPEND LIMBER_ANIM_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/anim/${anim_file})
endforeach()
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/anim_pages.c
  COMMAND limber_embed ${CMAKE_CURRENT_BINARY_DIR}/anim_pages.c tools/anim_html.h ${LIMBER_ANIM_ARGS}
  DEPENDS limber_embed ${LIMBER_ANIM_DEPENDS}
  COMMENT "Embedding the pages of limber animate (tools/anim/)")
list(APPEND LIMBER_CLI_SOURCES ${CMAKE_CURRENT_BINARY_DIR}/anim_pages.c)
add_executable(limber ${LIMBER_CLI_SOURCES})
target_compile_options(limber PRIVATE ${LIMBER_WARNINGS})
target_compile_definitions(limber PRIVATE _POSIX_C_SOURCE=200809L)
# limber mc runs its runs in threads (--jobs).
find_package(Threads REQUIRED)
target_link_libraries(limber PRIVATE limber_static Threads::Threads)
# mpirun -n K limber mc ... spreads a campaign over MPI ranks (OpenMPI from Debian's
# libopenmpi-dev; docs/montecarlo.md, "MPI"). Only the CLI links MPI, only tools/mc_mpi.c calls
# it, and a launch without mpirun never initializes it.
find_package(MPI QUIET COMPONENTS C)
option(LIMBER_MPI "Build limber mc with MPI (on when MPI is found)" ${MPI_C_FOUND})
if(LIMBER_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  target_link_libraries(limber PRIVATE MPI::MPI_C)
  target_compile_definitions(limber PRIVATE LIMBER_MPI=1)
endif()
# MAT files (-o out.mat) are written by libmatio (Debian libmatio-dev; docs/design.md says why):
# only the CLI links it, the engine library does not.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
target_link_libraries(limber PRIVATE PkgConfig::MATIO)
# limber plot draws with PLplot (its cairo drivers for PNG and PDF, its svg driver for SVG),
# the APNG frames are compressed by zlib, limber draw lays diagrams out with Graphviz
# (docs/cli.md says why these).
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
pkg_check_modules(GVC REQUIRED IMPORTED_TARGET libgvc)
find_package(ZLIB REQUIRED)
target_link_libraries(limber PRIVATE PkgConfig::PLPLOT PkgConfig::GVC ZLIB::ZLIB)
# limber tune searches the parameters with NLopt's COBYLA (Debian libnlopt-dev; docs/design.md
# says why): only the CLI links it.
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
target_link_libraries(limber PRIVATE PkgConfig::NLOPT)
# limber animate --flight inlines three.js from Debian's libjs-three into its page, read at run
# time from this folder (--three DIR or $LIMBER_THREE_DIR override it; docs/cli.md); its spline
# solves with LAPACKE.
set(LIMBER_THREE_DIR "/usr/share/javascript/three" CACHE PATH
    "where limber animate finds three.min.js (Debian libjs-three)")
target_compile_definitions(limber PRIVATE LIMBER_THREE_DIR="${LIMBER_THREE_DIR}")
target_include_directories(limber PRIVATE ${LAPACKE_INCLUDE})

include(cmake/install.cmake)
# The schemas for editors (limber schema --xsd / --json; docs/format.md, "Editor support").
install(FILES schemas/limber.xsd schemas/limber.schema.json
        DESTINATION ${CMAKE_INSTALL_DATADIR}/limber/schemas)

if(LIMBER_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(bench)
if(LIMBER_FUZZ)
  add_subdirectory(fuzz)
endif()
