cmake_minimum_required(VERSION 3.22)
project(swimfit VERSION 0.1.0 DESCRIPTION "Calibrate optimal-pacing models of sprint swimming (Wang & Wang 2006)" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SWIMFIT_BUILD_TESTS "Build the test suite" ON)
option(SWIMFIT_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(SWIMFIT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Unity builds (batches of 8 sources per translation unit) cut a clean
# build by a quarter to a third on two cores (measured: clang sanitizer tree
# 237 -> 168 s, gcc Release 170 -> 148 s); -DCMAKE_UNITY_BUILD=OFF for one source per unit.
if(NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()
option(SWIMFIT_PCH "Precompile the heavy third-party headers of the test suite" ON)
option(SWIMFIT_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; see scripts/fuzz)" OFF)

if(SWIMFIT_SANITIZE)
  # Eigen switches to its hand-made aligned allocator under ASan
  # (Memory.h checks __SANITIZE_ADDRESS__), but Debian's Ceres was built
  # without ASan and frees with plain free(): keep both on malloc's alignment.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SWIMFIT_FUZZ)
  # Everything (library, CLI, tests) is built with libFuzzer's coverage
  # instrumentation, ASan and UBSan; tests/fuzz links the targets with
  # -fsanitize=fuzzer. Same Eigen alignment setting as SWIMFIT_SANITIZE.
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SWIMFIT_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)

find_package(Ceres 2.1 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt 9 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_library(CSV_LIBRARY NAMES csv REQUIRED)
find_path(CSV_INCLUDE_DIR NAMES csv.h REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED ipopt>=3.11)

# clang's -Wconversion also warns on every signed/unsigned mix (gcc's does
# not in C++): index arithmetic, noise here.
set(SWIMFIT_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                     $<$<CXX_COMPILER_ID:Clang>:-Wno-sign-conversion>)
option(SWIMFIT_WERROR "Treat compiler warnings as errors (CI)" OFF)
if(SWIMFIT_WERROR)
  list(APPEND SWIMFIT_WARNINGS -Werror)
endif()

add_subdirectory(src)
include(cmake/python.cmake)

if(SWIMFIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SWIMFIT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(SWIMFIT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# find_package(swimfit) for C++ users.
include(CMakePackageConfigHelpers)
install(DIRECTORY include/swimfit DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS swimfit ${SWIMFIT_LAYERS} swimfit_libcsv swimfit_ipopt swimfit_cli EXPORT swimfitTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT swimfitTargets NAMESPACE swimfit:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/swimfit)
configure_package_config_file(cmake/swimfitConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/swimfitConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/swimfit)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/swimfitConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/swimfitConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/swimfitConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/swimfit)
