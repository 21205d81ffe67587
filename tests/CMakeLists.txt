find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per folder (tests/model, tests/control, ...), so a new
# test file needs no CMake edit and linking stays cheap on two cores.
file(GLOB CLEGGTUNE_TEST_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${CLEGGTUNE_TEST_DIRS})
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(folder ${dir} NAME)
  if(folder STREQUAL "bench" OR folder STREQUAL "install" OR folder STREQUAL "data")
    continue()
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*_test.cc)
  if(NOT sources)
    continue()
  endif()
  set(target cleggtune_${folder}_tests)
  add_executable(${target} ${sources})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${target} PRIVATE ${CLEGGTUNE_WARNINGS})
  target_link_libraries(${target} PRIVATE cleggtune GTest::gtest_main yaml-cpp
                        nlohmann_json::nlohmann_json)
  target_compile_definitions(${target} PRIVATE
    CLEGGTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    CLEGGTUNE_CLI="$<TARGET_FILE:cleggtune_cli>")
  if(folder STREQUAL "cli")
    # The documentation's mpirun lines run where the binary has MPI.
    target_compile_definitions(${target} PRIVATE CLEGGTUNE_TESTS_MPI=$<BOOL:${CLEGGTUNE_MPI}>)
  endif()
  add_dependencies(${target} cleggtune_cli cleggtune_bash_completion)
  if(folder STREQUAL "tuning")
    # The CI tuning study is run once per ctest run, on 1 and 2 threads, by
    # two fixture tests; the tuning tests replay it from these directories
    # (a few ms each) instead of re-running it in every test's process.
    set(fixtures ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
    target_compile_definitions(${target} PRIVATE CLEGGTUNE_FIXTURES_DIR="${fixtures}")
    foreach(threads 1 2)
      add_test(NAME Fixture.TuneCiStudyOn${threads}Threads
               COMMAND $<TARGET_FILE:cleggtune_cli> tune studies/pareto_ci.yaml --threads ${threads}
                       --overwrite --json --out ${fixtures}/pareto_ci_${threads}
               WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
      set_tests_properties(Fixture.TuneCiStudyOn${threads}Threads PROPERTIES
                           FIXTURES_SETUP ci_tuning_study TIMEOUT 600)
    endforeach()
    gtest_discover_tests(${target} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                         DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED ci_tuning_study)
  elseif(folder STREQUAL "mpi")
    # The MPI tests start several processes each and time how quickly a
    # lost rank is noticed: one at a time.
    gtest_discover_tests(${target} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                         DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  elseif(folder STREQUAL "slurm")
    # The Slurm test starts its own cluster (munged, slurmctld, slurmd) and
    # runs two-rank jobs on both cores: alone.
    gtest_discover_tests(${target} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                         DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  else()
    gtest_discover_tests(${target} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                         DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endforeach()

# A tiny consumer project built against the installed tree (find_package).
add_test(NAME Install.ConsumerFindsPackage
         COMMAND ${CMAKE_COMMAND}
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DBINARY_DIR=${PROJECT_BINARY_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.cmake)
set_tests_properties(Install.ConsumerFindsPackage PROPERTIES TIMEOUT 600)

# The runtime as a robot's build links it (C99, C++17, cleggtune_runtime alone).
add_subdirectory(runtime_link)

if(CLEGGTUNE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
