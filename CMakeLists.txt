cmake_minimum_required(VERSION 3.20)
project(cleggtune VERSION 0.1.0 LANGUAGES CXX)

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
# single-process program. Only src/common/mpi_executor.cc includes <mpi.h>.
set(CLEGGTUNE_MPI OFF)
if(CLEGGTUNE_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(CLEGGTUNE_MPI ON)
  endif()
endif()
message(STATUS "cleggtune: MPI ${CLEGGTUNE_MPI}")

# The library: every .cc under src/ except the CLI. Each folder mirrors
# include/cleggtune/<folder>; a new capability adds files, not CMake edits.
file(GLOB_RECURSE CLEGGTUNE_LIB_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
list(FILTER CLEGGTUNE_LIB_SOURCES EXCLUDE REGEX "/src/cli/")
if(CLEGGTUNE_MPI)
  list(FILTER CLEGGTUNE_LIB_SOURCES EXCLUDE REGEX "/src/common/mpi_stub\\.cc$")
else()
  list(FILTER CLEGGTUNE_LIB_SOURCES EXCLUDE REGEX "/src/common/mpi_executor\\.cc$")
endif()

add_library(cleggtune ${CLEGGTUNE_LIB_SOURCES})
add_library(cleggtune::cleggtune ALIAS cleggtune)
target_include_directories(cleggtune PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(cleggtune PRIVATE -Wall -Wextra -Wpedantic)
# Public headers use only Eigen; SUNDIALS, NLopt, Ceres, yaml-cpp, zstd, lz4,
# SQLite stay private.
target_link_libraries(cleggtune
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial
          yaml-cpp nlohmann_json::nlohmann_json NLopt::nlopt Ceres::ceres
          PkgConfig::ZSTD PkgConfig::LZ4 PkgConfig::SQLITE3)
target_compile_definitions(cleggtune PRIVATE
  CLEGGTUNE_VERSION="${PROJECT_VERSION}")
if(CLEGGTUNE_MPI)
  target_link_libraries(cleggtune PRIVATE MPI::MPI_CXX)
  target_compile_definitions(cleggtune PRIVATE CLEGGTUNE_HAVE_MPI=1)
endif()

file(GLOB_RECURSE CLEGGTUNE_CLI_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cc)
add_executable(cleggtune_cli ${CLEGGTUNE_CLI_SOURCES})
set_target_properties(cleggtune_cli PROPERTIES OUTPUT_NAME cleggtune)
target_compile_options(cleggtune_cli PRIVATE -Wall -Wextra)
target_include_directories(cleggtune_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cleggtune_cli PRIVATE cleggtune CLI11::CLI11
                      nlohmann_json::nlohmann_json yaml-cpp)
target_compile_definitions(cleggtune_cli PRIVATE
  CLEGGTUNE_VERSION="${PROJECT_VERSION}")

# ---- install + package config ------------------------------------------------
install(TARGETS cleggtune EXPORT cleggtuneTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS cleggtune_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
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
endif()
