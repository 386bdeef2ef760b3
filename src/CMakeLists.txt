# Library sources: every .cpp under src/ but the CLI's.
file(GLOB_RECURSE SWIMFIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER SWIMFIT_SOURCES EXCLUDE REGEX "/cli/")
file(GLOB SWIMFIT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_library(swimfit ${SWIMFIT_SOURCES})
add_library(swimfit::swimfit ALIAS swimfit)
target_include_directories(swimfit PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(swimfit PRIVATE ${CSV_INCLUDE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_compile_options(swimfit PRIVATE ${SWIMFIT_WARNINGS})
target_link_libraries(swimfit
  PUBLIC Ceres::ceres Eigen3::Eigen Boost::headers
  PRIVATE SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared tomlplusplus::tomlplusplus
          nlohmann_json::nlohmann_json fmt::fmt ${CSV_LIBRARY})
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/swimfit_version.hpp)

add_executable(swimfit_cli ${SWIMFIT_CLI_SOURCES})
set_target_properties(swimfit_cli PROPERTIES OUTPUT_NAME swimfit RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_include_directories(swimfit_cli PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_compile_options(swimfit_cli PRIVATE ${SWIMFIT_WARNINGS})
target_link_libraries(swimfit_cli PRIVATE swimfit CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
