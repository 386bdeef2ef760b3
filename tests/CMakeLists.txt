find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB SWIMFIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(swimfit_tests main.cpp ${SWIMFIT_TEST_SOURCES})
target_compile_options(swimfit_tests PRIVATE ${SWIMFIT_WARNINGS})
# The suite's own code is assertions and small loops: -O1 compiles it faster
# than -O3 (with the precompiled headers, 74 -> 64 s for the suite on two
# cores), and the library it tests keeps the build's level.
if(CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$")
  target_compile_options(swimfit_tests PRIVATE -O1)
endif()
target_compile_definitions(swimfit_tests PRIVATE
  SWIMFIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SWIMFIT_CLI="$<TARGET_FILE:swimfit_cli>")
target_link_libraries(swimfit_tests PRIVATE swimfit GTest::gtest
                      nlohmann_json::nlohmann_json fmt::fmt SUNDIALS::cvodes_shared)
add_dependencies(swimfit_tests swimfit_cli)
# The suite follows CMAKE_UNITY_BUILD: batches of test files compile as one
# unit (measured, gcc: 67 -> 43 s for the suite on two cores), which is why
# each file keeps its helpers in its own namespace (swimfit::test_<file>).
gtest_discover_tests(swimfit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
if(SWIMFIT_PCH)
  # The heavy third-party headers, parsed once for the whole suite.
  target_precompile_headers(swimfit_tests PRIVATE <gtest/gtest.h> <nlohmann/json.hpp>
                            <fmt/format.h> <ceres/ceres.h> <filesystem> <fstream> <string> <vector>)
endif()

# The Python module (cmake/python.cmake), by pytest with Debian's python3.
if(SWIMFIT_PYTHON)
  add_test(NAME Python.Module
           COMMAND ${PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # COST: started first, beside the suite, rather than alone at its end.
  set_tests_properties(Python.Module PROPERTIES TIMEOUT 300 COST 1000 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SWIMFIT_CLI=$<TARGET_FILE:swimfit_cli>;SWIMFIT_BUILD_DIR=${PROJECT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1")
endif()

# The HTML report in headless Chromium (tests/render); it says it is skipped
# where chromium is not installed.
if(PYTHON_EXECUTABLE OR EXISTS /usr/bin/python3)
  if(NOT PYTHON_EXECUTABLE)
    set(PYTHON_EXECUTABLE /usr/bin/python3)
  endif()
  add_test(NAME Html.RendersInChromium
           COMMAND ${PYTHON_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/render
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(Html.RendersInChromium PROPERTIES TIMEOUT 300 COST 1000
    SKIP_REGULAR_EXPRESSION "chromium is not installed"
    ENVIRONMENT "SWIMFIT_CLI=$<TARGET_FILE:swimfit_cli>;PYTHONDONTWRITEBYTECODE=1")
endif()
