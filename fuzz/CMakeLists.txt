# libFuzzer targets (docs/fuzzing.md). Built only with -DLIMBER_FUZZ=ON under clang, which the
# asan-clang and fuzz presets set: the library is then compiled with -fsanitize=fuzzer-no-link
# (coverage for libFuzzer, no main), and each target links libFuzzer's main.
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LIMBER_FUZZ needs clang (libFuzzer): configure with the fuzz preset")
endif()

function(limber_fuzz_target name src)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${src})
  target_compile_options(${name} PRIVATE ${LIMBER_WARNINGS} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE _POSIX_C_SOURCE=200809L
    LIMBER_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ${ARGN})
  target_link_libraries(${name} PRIVATE limber_static)
endfunction()

limber_fuzz_target(fuzz_xml diagram.c FUZZ_FORMAT=LB_FORMAT_XML)
limber_fuzz_target(fuzz_json diagram.c FUZZ_FORMAT=LB_FORMAT_JSON)
limber_fuzz_target(fuzz_expr expr.c)
limber_fuzz_target(fuzz_lin_json lin_json.c)
limber_fuzz_target(fuzz_trajectory trajectory.c)

# Inputs the fuzzers once found (fuzz/regressions/TARGET/*), replayed by ctest in this build:
# each must now pass every oracle.
foreach(t xml json expr lin_json trajectory)
  file(GLOB inputs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t}/*)
  if(inputs)
    add_test(NAME fuzz_${t}_regressions COMMAND fuzz_${t} -timeout=10 -rss_limit_mb=2048 ${inputs})
  endif()
endforeach()
