cmake_minimum_required(VERSION 3.20)
project(cleggtune VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CLEGGTUNE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CLEGGTUNE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(CLEGGTUNE_WITH_MPI "Distribute tune and reproduce over MPI ranks when MPI is found" ON)
# CI turns this on: the project's code and tests compile warning-free.
option(CLEGGTUNE_WERROR "Treat compiler warnings as errors (-Werror)" OFF)
set(CLEGGTUNE_WARNINGS -Wall -Wextra)
if(CLEGGTUNE_WERROR)
  list(APPEND CLEGGTUNE_WARNINGS -Werror)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(NLopt REQUIRED)
find_package(Ceres REQUIRED)
# ROS 2 bags: MCAP chunk compression (zstd, lz4) and rosbag2's SQLite3
# storage; used by one file each under src/ident/bag/, private to the library.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
# MPI is optional (docs/distributed.md): with it, `mpirun -n K cleggtune tune`
# spreads a study over K processes; without it the binary is the same
# single-process program. Only src/exec/mpi_executor.cc includes <mpi.h>.
set(CLEGGTUNE_MPI OFF)
if(CLEGGTUNE_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(CLEGGTUNE_MPI ON)
  endif()
endif()
message(STATUS "cleggtune: MPI ${CLEGGTUNE_MPI}")

# The controller runtime (docs/runtime.md): the laws, the manipulator's
# kinematics, the reference generators and the C API of
# include/cleggtune/runtime.h, on Eigen and the standard library alone, for a
# robot to link. Built once (one object library) into a shared and a static
# library; the main library links the static one, so the simulator runs
# exactly this code. Besides src/model, src/control, src/task and
# src/runtime it takes the two standard-library-only files the key ranges
# need (schema.cc: Range; number_format.cc: how a number is written).
file(GLOB_RECURSE CLEGGTUNE_RUNTIME_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/model/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/src/control/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/src/task/*.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/src/runtime/*.cc)
list(APPEND CLEGGTUNE_RUNTIME_SOURCES
     ${CMAKE_CURRENT_SOURCE_DIR}/src/schema/schema.cc
     ${CMAKE_CURRENT_SOURCE_DIR}/src/common/number_format.cc)
add_library(cleggtune_runtime_objects OBJECT ${CLEGGTUNE_RUNTIME_SOURCES})
target_include_directories(cleggtune_runtime_objects PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(cleggtune_runtime_objects PRIVATE ${CLEGGTUNE_WARNINGS} -Wpedantic)
target_link_libraries(cleggtune_runtime_objects PUBLIC Eigen3::Eigen)
foreach(kind SHARED STATIC)
  set(target cleggtune_runtime)
  if(kind STREQUAL "STATIC")
    set(target cleggtune_runtime_static)
  endif()
  add_library(${target} ${kind} $<TARGET_OBJECTS:cleggtune_runtime_objects>)
  add_library(cleggtune::${target} ALIAS ${target})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME cleggtune_runtime)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC Eigen3::Eigen)
endforeach()
set_target_properties(cleggtune_runtime PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
# Nothing but libstdc++, libm and libc: an undefined symbol is a link error.
target_link_options(cleggtune_runtime PRIVATE -Wl,--no-undefined)

# The library: every .cc under src/ except the CLI. Each folder mirrors
# include/cleggtune/<folder>; a new capability adds files, not CMake edits.
file(GLOB_RECURSE CLEGGTUNE_LIB_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
list(FILTER CLEGGTUNE_LIB_SOURCES EXCLUDE REGEX "/src/cli/")
list(REMOVE_ITEM CLEGGTUNE_LIB_SOURCES ${CLEGGTUNE_RUNTIME_SOURCES})  # one copy: the runtime's
if(CLEGGTUNE_MPI)
  list(FILTER CLEGGTUNE_LIB_SOURCES EXCLUDE REGEX "/src/exec/mpi_stub\\.cc$")
else()
  list(FILTER CLEGGTUNE_LIB_SOURCES EXCLUDE REGEX "/src/exec/mpi_executor\\.cc$")
endif()

add_library(cleggtune ${CLEGGTUNE_LIB_SOURCES})
add_library(cleggtune::cleggtune ALIAS cleggtune)
target_include_directories(cleggtune PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(cleggtune PRIVATE ${CLEGGTUNE_WARNINGS} -Wpedantic)
# Public headers use only Eigen; SUNDIALS, NLopt, Ceres, yaml-cpp, zstd, lz4,
# SQLite stay private.
target_link_libraries(cleggtune
  PUBLIC cleggtune_runtime_static Eigen3::Eigen Threads::Threads
  PRIVATE SUNDIALS::cvode SUNDIALS::nvecserial
          yaml-cpp nlohmann_json::nlohmann_json NLopt::nlopt Ceres::ceres
          PkgConfig::ZSTD PkgConfig::LZ4 PkgConfig::SQLITE3)
target_compile_definitions(cleggtune PRIVATE
  CLEGGTUNE_VERSION="${PROJECT_VERSION}")
if(CLEGGTUNE_MPI)
  target_link_libraries(cleggtune PRIVATE MPI::MPI_CXX)
  target_compile_definitions(cleggtune PRIVATE CLEGGTUNE_HAVE_MPI=1)
endif()

# The whole C API in one shared library (the runtime and the study loader,
# cleggtune_controller_load, from the main library): what Python's ctypes, a
# MATLAB MEX or a C program that reads study files loads.
add_library(cleggtune_c SHARED $<TARGET_OBJECTS:cleggtune_runtime_objects>)
target_include_directories(cleggtune_c PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cleggtune_c PRIVATE cleggtune)
target_link_options(cleggtune_c PRIVATE -Wl,--undefined=cleggtune_controller_load -Wl,--no-undefined)

file(GLOB_RECURSE CLEGGTUNE_CLI_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cc)
add_executable(cleggtune_cli ${CLEGGTUNE_CLI_SOURCES})
set_target_properties(cleggtune_cli PROPERTIES OUTPUT_NAME cleggtune)
target_compile_options(cleggtune_cli PRIVATE ${CLEGGTUNE_WARNINGS})
target_include_directories(cleggtune_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cleggtune_cli PRIVATE cleggtune CLI11::CLI11
                      nlohmann_json::nlohmann_json yaml-cpp)
target_compile_definitions(cleggtune_cli PRIVATE
  CLEGGTUNE_VERSION="${PROJECT_VERSION}")

# Bash completion, generated by the binary from its own commands and options
# (so it cannot drift from them) each time the binary is rebuilt.
set(CLEGGTUNE_BASH_COMPLETION ${CMAKE_CURRENT_BINARY_DIR}/completions/cleggtune)
add_custom_command(OUTPUT ${CLEGGTUNE_BASH_COMPLETION}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/completions
  COMMAND cleggtune_cli completion bash --output ${CLEGGTUNE_BASH_COMPLETION}
  DEPENDS cleggtune_cli
  COMMENT "Generating the bash completion of cleggtune")
add_custom_target(cleggtune_bash_completion ALL DEPENDS ${CLEGGTUNE_BASH_COMPLETION})

# ---- install + package config ------------------------------------------------
# The runtime is a package of its own (find_package(cleggtune_runtime):
# cleggtune::cleggtune_runtime, cleggtune::cleggtune_runtime_static; only
# Eigen is looked for) and a pkg-config file, cleggtune_runtime.pc; the
# cleggtune package finds it as a dependency of the main library.
install(TARGETS cleggtune_runtime cleggtune_runtime_static EXPORT cleggtune_runtimeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT cleggtune_runtimeTargets NAMESPACE cleggtune::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cleggtune_runtime)
configure_package_config_file(cmake/cleggtune_runtimeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/cleggtune_runtimeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cleggtune_runtime)
write_basic_package_version_file(
  ${CMAKE_CURRENT_BINARY_DIR}/cleggtune_runtimeConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cleggtune_runtimeConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/cleggtune_runtimeConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cleggtune_runtime)
file(RELATIVE_PATH CLEGGTUNE_PC_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(cmake/cleggtune_runtime.pc.in ${CMAKE_CURRENT_BINARY_DIR}/cleggtune_runtime.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cleggtune_runtime.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

install(TARGETS cleggtune cleggtune_c EXPORT cleggtuneTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS cleggtune_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${CLEGGTUNE_BASH_COMPLETION}
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
install(DIRECTORY include/cleggtune DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT cleggtuneTargets NAMESPACE cleggtune::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cleggtune)
configure_package_config_file(cmake/cleggtuneConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/cleggtuneConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cleggtune)
write_basic_package_version_file(
  ${CMAKE_CURRENT_BINARY_DIR}/cleggtuneConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cleggtuneConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/cleggtuneConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cleggtune)

# ---- tests -------------------------------------------------------------------
if(CLEGGTUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(examples)
endif()

# ---- fuzzing (docs/fuzzing.md) -------------------------------------------------
# Every build with tests replays the fuzz targets' seeds and regression
# inputs under ctest; CLEGGTUNE_FUZZ=ON (clang, scripts/fuzz) builds the
# libFuzzer targets and the sanitizer build of the reader tests instead.
option(CLEGGTUNE_FUZZ "Build the libFuzzer targets and sanitized reader tests (clang; see scripts/fuzz)" OFF)
add_subdirectory(fuzz)
