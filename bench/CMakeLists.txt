file(GLOB LIMBER_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c)
foreach(src ${LIMBER_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/benchlib.c)
  target_compile_options(${name} PRIVATE ${LIMBER_WARNINGS})
  target_compile_definitions(${name} PRIVATE _POSIX_C_SOURCE=200809L
    LIMBER_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LIMBER_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_link_libraries(${name} PRIVATE limber_static)
endforeach()

# bench_output writes CSV through the CLI's own writer and number printer.
find_package(Threads REQUIRED)
target_sources(bench_output PRIVATE ${PROJECT_SOURCE_DIR}/tools/csv.c
  ${PROJECT_SOURCE_DIR}/tools/numfmt.c)
target_include_directories(bench_output PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_output PRIVATE Threads::Threads)
