# One test executable per module (tests/test_<module>.c), run by ctest. Tests may include
# internal headers: they test modules, not only the public API.
file(GLOB LIMBER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${LIMBER_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/testlib.c)
  target_compile_options(${name} PRIVATE ${LIMBER_WARNINGS})
  target_compile_definitions(${name} PRIVATE _POSIX_C_SOURCE=200809L
    LIMBER_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LIMBER_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE limber_static)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()

# Script-driven tests (CLI, golden bad diagrams, examples against references).
file(GLOB LIMBER_TEST_SCRIPTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli_*.sh)
foreach(script ${LIMBER_TEST_SCRIPTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME ${name} COMMAND bash ${script} $<TARGET_FILE:limber> ${PROJECT_SOURCE_DIR}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
# cli_animate loads its pages in Chromium; without chromium installed it says so and skips.
set_tests_properties(cli_animate PROPERTIES SKIP_RETURN_CODE 77)

# Reference checks written in Python (tests/ref_*.py): independent numpy/scipy computations
# compared with limber's output. Debian's own python3 (where tools/bootstrap installs numpy and
# scipy) is preferred over any other python3 on the PATH. Run as: python3 ref_X.py limber src-dir.
find_program(LIMBER_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT LIMBER_PYTHON3)
  find_program(LIMBER_PYTHON3 python3 REQUIRED)
endif()
file(GLOB LIMBER_TEST_PY CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ref_*.py)
foreach(script ${LIMBER_TEST_PY})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME ${name} COMMAND ${LIMBER_PYTHON3} ${script} $<TARGET_FILE:limber> ${PROJECT_SOURCE_DIR}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

# The longest tests start first under ctest -j: a fresh clone (CI) has no
# Testing/Temporary/CTestCostData.txt, so without a COST ctest starts tests in the order above
# and a long one that starts last keeps one core busy alone at the end. The costs are the
# seconds each took in the asan-clang suite of a CI run (the slowest preset; for the four that
# suite leaves out, CMakePresets.json, their gcc time scaled alike); only the order they give
# matters.
foreach(cost_pair ref_vehicle3d:60 cli_ascent:45 ref_ascent:44 test_aero_momentum:40 cli_limits:58 cli_mc:25 cli_campaign:40 test_alloc_core:39 cli_animate:38 cli_worked_example:37
    cli_tune:36 cli_bad:35 test_threads:32 cli_progress:31 cli_csv_faults:27 cli_plot:19
    cli_schema:17 cli_package:17)
  string(REPLACE ":" ";" cost_pair ${cost_pair})
  list(GET cost_pair 0 cost_test)
  list(GET cost_pair 1 cost_value)
  if(TEST ${cost_test})
    set_tests_properties(${cost_test} PROPERTIES COST ${cost_value})
  endif()
endforeach()

# ---- plugins ---------------------------------------------------------------------------------
# The allocation-failure sweep's counting allocator (tests/alloc_test.c).
target_sources(test_alloc_fail PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/alloc_test.c)
# The CSV writer's number printer is the CLI's (tools/numfmt.c).
target_sources(test_numfmt PRIVATE ${PROJECT_SOURCE_DIR}/tools/numfmt.c)

# Test plugins, right and wrong on purpose (tests/plugins/*.c -> tests/plugins/NAME.so), used by
# test_plugin and cli_plugin.sh.
file(GLOB LIMBER_TEST_PLUGINS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plugins/*.c)
foreach(src ${LIMBER_TEST_PLUGINS})
  get_filename_component(name ${src} NAME_WE)
  add_library(test_plugin_${name} MODULE ${src})
  target_include_directories(test_plugin_${name} PRIVATE ${PROJECT_SOURCE_DIR}/engine/include)
  target_compile_options(test_plugin_${name} PRIVATE ${LIMBER_WARNINGS})
  set_target_properties(test_plugin_${name} PROPERTIES PREFIX "" OUTPUT_NAME ${name}
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/plugins)
  if(TARGET test_plugin)
    add_dependencies(test_plugin test_plugin_${name})
  endif()
endforeach()
if(TARGET test_plugin)
  target_compile_definitions(test_plugin PRIVATE
    LIMBER_TEST_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/plugins")
endif()

# The built-in Atmosphere's file built unchanged as a plugin: blocks/aero/aero.h is found from
# the source tree, the rest from the public headers only.
target_include_directories(test_plugin_aero_atmosphere PRIVATE ${PROJECT_SOURCE_DIR})

# One compiled system run by several threads at once (tests/test_threads.c).
target_link_libraries(test_threads PRIVATE Threads::Threads)

# The MAT sink of the CLI (tools/mat.c) and libmatio, which it writes through.
target_sources(test_mat PRIVATE ${PROJECT_SOURCE_DIR}/tools/mat.c)
target_link_libraries(test_mat PRIVATE PkgConfig::MATIO)
