add_library(swimfit
  control/structure.cpp
  control/optimal.cpp
  calibration/residuals.cpp
  calibration/calibrate.cpp
  io/records.cpp
  io/spec.cpp
  io/report.cpp
  io/atomic_write.cpp
  check/cvodes_integrator.cpp
)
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

add_executable(swimfit_cli cli/main.cpp)
set_target_properties(swimfit_cli PROPERTIES OUTPUT_NAME swimfit RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_include_directories(swimfit_cli PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_compile_options(swimfit_cli PRIVATE ${SWIMFIT_WARNINGS})
target_link_libraries(swimfit_cli PRIVATE swimfit CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
