# Fuzzing (docs/fuzzing.md). One libFuzzer target per reader of hostile
# input, fuzz/<target>_fuzz.cc, each a LLVMFuzzerTestOneInput that calls the
# reader and tolerates only its documented refusals (fuzz_target.h):
#
#   - in every build with tests: a replay driver per target (replay_main.cc
#     around the same source, no libFuzzer needed) and a ctest test,
#     Fuzz.<target>, that feeds it the seeds and fuzz/regressions/<target>/;
#   - with CLEGGTUNE_FUZZ=ON (clang; scripts/fuzz configures build-fuzz/):
#     the libFuzzer binaries cleggtune_fuzz_<target> (-fsanitize=fuzzer,
#     address,undefined) over only the sources the readers need, and
#     cleggtune_sanitized_tests, the bag, CDR, log and config tests under
#     ASan + UBSan (ctest in build-fuzz/fuzz runs them and the targets over
#     their seeds and regression inputs).
set(CLEGGTUNE_FUZZ_TARGETS mcap cdr ros2msg sqlite csv_log study_yaml)

# Seeds: the committed fixtures where they are, and the small inputs of
# fuzz/seeds/<target> (fuzz/make_seeds.py writes the generated ones).
set(fuzz_bags ${PROJECT_SOURCE_DIR}/tests/data/bags)
file(GLOB seeds_mcap ${fuzz_bags}/*.mcap)
file(GLOB seeds_cdr ${fuzz_bags}/*.cdr)
set(seeds_ros2msg)
set(seeds_sqlite ${fuzz_bags}/short_sqlite/short_sqlite_0.db3)
set(seeds_csv_log ${PROJECT_SOURCE_DIR}/data/platform.csv)
file(GLOB seeds_study_yaml ${PROJECT_SOURCE_DIR}/studies/*.yaml ${PROJECT_SOURCE_DIR}/tuning/*.yaml)
foreach(t ${CLEGGTUNE_FUZZ_TARGETS})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${t})
    list(APPEND seeds_${t} ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${t})
  endif()
  # One path a line, for scripts/fuzz.
  list(JOIN seeds_${t} "\n" lines)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${t}.seeds "${lines}\n")
endforeach()

if(NOT CLEGGTUNE_FUZZ)
  if(CLEGGTUNE_BUILD_TESTS)
    add_library(cleggtune_fuzz_replay_main OBJECT replay_main.cc)
    target_compile_options(cleggtune_fuzz_replay_main PRIVATE ${CLEGGTUNE_WARNINGS})
    foreach(t ${CLEGGTUNE_FUZZ_TARGETS})
      add_executable(cleggtune_fuzz_replay_${t} ${t}_fuzz.cc $<TARGET_OBJECTS:cleggtune_fuzz_replay_main>)
      target_include_directories(cleggtune_fuzz_replay_${t} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
      target_compile_options(cleggtune_fuzz_replay_${t} PRIVATE ${CLEGGTUNE_WARNINGS})
      target_link_libraries(cleggtune_fuzz_replay_${t} PRIVATE cleggtune yaml-cpp)
      target_compile_definitions(cleggtune_fuzz_replay_${t} PRIVATE CLEGGTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
      add_test(NAME Fuzz.${t} COMMAND cleggtune_fuzz_replay_${t} ${seeds_${t}}
                                      ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
      set_tests_properties(Fuzz.${t} PROPERTIES TIMEOUT 300)
    endforeach()
  endif()
  return()
endif()

# ---- the fuzz tree (clang) ----------------------------------------------------
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CLEGGTUNE_FUZZ needs clang (libFuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++, as scripts/fuzz does")
endif()
set(fuzz_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)

# The readers and what they call (not the whole library: simulation,
# tuning, identification and reports stay out, which keeps this build short).
file(GLOB fuzz_core_sources CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/common/*.cc ${PROJECT_SOURCE_DIR}/src/exec/*.cc ${PROJECT_SOURCE_DIR}/src/render/*.cc
     ${PROJECT_SOURCE_DIR}/src/schema/*.cc ${PROJECT_SOURCE_DIR}/src/study/study_config.cc
     ${PROJECT_SOURCE_DIR}/src/study/reference_points.cc
     ${PROJECT_SOURCE_DIR}/src/control/*.cc ${PROJECT_SOURCE_DIR}/src/ident/bag/*.cc
     ${PROJECT_SOURCE_DIR}/src/keys/*.cc ${PROJECT_SOURCE_DIR}/src/task/*.cc ${PROJECT_SOURCE_DIR}/src/runtime/*.cc)
list(FILTER fuzz_core_sources EXCLUDE REGEX "/src/exec/mpi_executor\\.cc$")
list(APPEND fuzz_core_sources ${PROJECT_SOURCE_DIR}/src/ident/platform_log.cc ${PROJECT_SOURCE_DIR}/src/sim/scenario.cc
     ${PROJECT_SOURCE_DIR}/src/ident/csv_log_reader.cc ${PROJECT_SOURCE_DIR}/src/ident/csv_log_writer.cc
     ${PROJECT_SOURCE_DIR}/src/ident/log_time_base.cc
     ${PROJECT_SOURCE_DIR}/src/model/parameters.cc)
add_library(cleggtune_fuzz_core STATIC ${fuzz_core_sources})
target_include_directories(cleggtune_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
target_compile_options(cleggtune_fuzz_core PRIVATE ${fuzz_sanitizers} -fsanitize=fuzzer-no-link)
target_compile_definitions(cleggtune_fuzz_core PRIVATE CLEGGTUNE_VERSION="${PROJECT_VERSION}")
target_link_libraries(cleggtune_fuzz_core
  PUBLIC Eigen3::Eigen Threads::Threads yaml-cpp nlohmann_json::nlohmann_json
         PkgConfig::ZSTD PkgConfig::LZ4 PkgConfig::SQLITE3)
target_link_options(cleggtune_fuzz_core INTERFACE -fsanitize=address,undefined)

enable_testing()
foreach(t ${CLEGGTUNE_FUZZ_TARGETS})
  add_executable(cleggtune_fuzz_${t} ${t}_fuzz.cc)
  target_include_directories(cleggtune_fuzz_${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(cleggtune_fuzz_${t} PRIVATE ${fuzz_sanitizers} -fsanitize=fuzzer)
  target_link_options(cleggtune_fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(cleggtune_fuzz_${t} PRIVATE cleggtune_fuzz_core)
  target_compile_definitions(cleggtune_fuzz_${t} PRIVATE CLEGGTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The seeds and regression inputs once, under the sanitizers (libFuzzer
  # runs files given one by one; directories would be corpora to fuzz).
  set(inputs)
  foreach(path ${seeds_${t}} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
    if(IS_DIRECTORY ${path})
      file(GLOB files CONFIGURE_DEPENDS ${path}/*)
      list(APPEND inputs ${files})
    else()
      list(APPEND inputs ${path})
    endif()
  endforeach()
  add_test(NAME Fuzz.${t} COMMAND cleggtune_fuzz_${t} -rss_limit_mb=2048 -timeout=10 ${inputs})
  set_tests_properties(Fuzz.${t} PROPERTIES TIMEOUT 300)
endforeach()
add_custom_target(cleggtune_fuzz_all)
foreach(t ${CLEGGTUNE_FUZZ_TARGETS})
  add_dependencies(cleggtune_fuzz_all cleggtune_fuzz_${t})
endforeach()

# The bag, CDR, log and config tests under ASan + UBSan (the test files of
# those readers, new ones included by their names). The few steps that run
# the CLI run the normal build's (scripts/fuzz tests builds it when missing).
find_package(GTest REQUIRED)
set(CLEGGTUNE_FUZZ_CLI ${PROJECT_SOURCE_DIR}/build/cleggtune CACHE FILEPATH
    "The cleggtune binary that the sanitized tests' CLI steps run")
file(GLOB sanitized_test_sources CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/tests/ident/bag*_test.cc ${PROJECT_SOURCE_DIR}/tests/ident/cdr*_test.cc
     ${PROJECT_SOURCE_DIR}/tests/ident/ros2msg*_test.cc ${PROJECT_SOURCE_DIR}/tests/ident/mcap*_test.cc
     ${PROJECT_SOURCE_DIR}/tests/ident/sqlite*_test.cc ${PROJECT_SOURCE_DIR}/tests/ident/platform_log*_test.cc
     ${PROJECT_SOURCE_DIR}/tests/ident/log_reader*_test.cc ${PROJECT_SOURCE_DIR}/tests/study/*_test.cc
     ${PROJECT_SOURCE_DIR}/tests/common/csv*_test.cc)
# These two write their inputs with the report and tuning writers (a run log,
# a front file), which this build leaves out; the normal build runs them.
list(FILTER sanitized_test_sources EXCLUDE REGEX "/tests/study/(reference_file|ros2_parameters)_test\\.cc$")
# What those tests reach beyond the readers (a bag test reads an identify
# study: the identification, the simulator, the model), for the tests only.
file(GLOB sanitized_extra_sources CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/ident/*.cc ${PROJECT_SOURCE_DIR}/src/metrics/*.cc
     ${PROJECT_SOURCE_DIR}/src/model/*.cc ${PROJECT_SOURCE_DIR}/src/sim/*.cc
     ${PROJECT_SOURCE_DIR}/src/study/*.cc)
list(REMOVE_ITEM sanitized_extra_sources ${fuzz_core_sources})
list(FILTER sanitized_extra_sources EXCLUDE REGEX "/src/ident/ident_report\\.cc$")
add_library(cleggtune_sanitized_extra STATIC ${sanitized_extra_sources})
target_compile_options(cleggtune_sanitized_extra PRIVATE ${fuzz_sanitizers})
target_link_libraries(cleggtune_sanitized_extra PUBLIC cleggtune_fuzz_core
  SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial Ceres::ceres)
add_executable(cleggtune_sanitized_tests ${sanitized_test_sources})
target_include_directories(cleggtune_sanitized_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_options(cleggtune_sanitized_tests PRIVATE ${fuzz_sanitizers})
target_link_libraries(cleggtune_sanitized_tests PRIVATE cleggtune_sanitized_extra cleggtune_fuzz_core GTest::gtest_main)
target_compile_definitions(cleggtune_sanitized_tests PRIVATE
  CLEGGTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CLEGGTUNE_CLI="${CLEGGTUNE_FUZZ_CLI}")
add_test(NAME Sanitized.BagCdrLogAndConfigTests COMMAND cleggtune_sanitized_tests
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Sanitized.BagCdrLogAndConfigTests PROPERTIES TIMEOUT 900)
