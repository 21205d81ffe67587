# Benchmarks are programs, not tests: each tests/bench/*_bench.cc becomes its
# own executable (build target `benchmarks` builds them all).
find_package(benchmark REQUIRED)
file(GLOB CLEGGTUNE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
add_custom_target(benchmarks)
foreach(src ${CLEGGTUNE_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} EXCLUDE_FROM_ALL ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${name} PRIVATE ${CLEGGTUNE_WARNINGS})
  target_link_libraries(${name} PRIVATE cleggtune benchmark::benchmark_main)
  target_compile_definitions(${name} PRIVATE CLEGGTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(benchmarks ${name})
endforeach()
