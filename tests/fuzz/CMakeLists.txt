# libFuzzer targets (SWIMFIT_FUZZ=ON, clang): one executable per fuzz_<name>.cpp,
# built into ${PROJECT_BINARY_DIR}/fuzz. The top-level CMakeLists.txt compiles
# everything with -fsanitize=fuzzer-no-link,address,undefined; here the
# targets are linked with -fsanitize=fuzzer,address,undefined. Run them with
# scripts/fuzz; seed corpora are in corpus/<name>/, dictionaries in dict/.
set(SWIMFIT_FUZZ_TARGETS records spec profile fit_json cli_numbers)

# The CLI sources that the fit-JSON and command-line targets call into
# (ReadFitJson is file-local to model_source.cpp: reached via LoadModel).
set(SWIMFIT_FUZZ_CLI_SOURCES
    ${PROJECT_SOURCE_DIR}/src/cli/model_source.cpp
    ${PROJECT_SOURCE_DIR}/src/cli/uncertainty_options.cpp)

foreach(name IN LISTS SWIMFIT_FUZZ_TARGETS)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE ${SWIMFIT_WARNINGS})
  target_compile_definitions(fuzz_${name} PRIVATE SWIMFIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(fuzz_${name} PRIVATE swimfit)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()

target_link_libraries(fuzz_records PRIVATE fmt::fmt)

# Debian's toml++ is a prebuilt shared library, invisible to libFuzzer's
# coverage. Compile its implementation into the spec target (same header,
# same TOML_* settings as the library): the parser is then instrumented.
target_sources(fuzz_spec PRIVATE toml_implementation.cpp)
target_link_libraries(fuzz_spec PRIVATE tomlplusplus::tomlplusplus)

foreach(name fit_json cli_numbers)
  target_sources(fuzz_${name} PRIVATE ${SWIMFIT_FUZZ_CLI_SOURCES})
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src/cli)
  target_link_libraries(fuzz_${name} PRIVATE CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
endforeach()
