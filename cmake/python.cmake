# The Python module `swimfit` (pybind11): the package python/swimfit with its
# extension _swimfit (src/python), built into ${PROJECT_BINARY_DIR}/python so
# that `PYTHONPATH=build/python python3 -c "import swimfit"` works, and
# installed where /usr/bin/python3 finds it. On by default when pybind11 is
# found, off in the sanitizer and fuzzing trees (an instrumented module does
# not load into an uninstrumented interpreter).

# Debian's interpreter, which the Debian packages (numpy, pandas, pytest)
# belong to, even when another python3 comes first on PATH.
if(NOT DEFINED PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the swimfit module is for")
endif()
set(swimfit_python_default OFF)
if(NOT SWIMFIT_SANITIZE AND NOT SWIMFIT_FUZZ)
  find_package(pybind11 2.10 CONFIG QUIET)
  if(pybind11_FOUND)
    set(swimfit_python_default ON)
  endif()
endif()
option(SWIMFIT_PYTHON "Build the Python module swimfit (pybind11) into build/python"
       ${swimfit_python_default})
if(NOT SWIMFIT_PYTHON)
  return()
endif()
if(NOT pybind11_FOUND)
  find_package(pybind11 2.10 CONFIG REQUIRED)  # fails with CMake's message: pybind11-dev
endif()

set(SWIMFIT_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
# NO_EXTRAS: no link-time optimisation (it triples the link time for nothing
# measurable: the work is in the static layers, compiled -O3 already).
pybind11_add_module(swimfit_python MODULE NO_EXTRAS ${PROJECT_SOURCE_DIR}/src/python/swimfit_module.cpp)
set_target_properties(swimfit_python PROPERTIES OUTPUT_NAME _swimfit
                      LIBRARY_OUTPUT_DIRECTORY ${SWIMFIT_PYTHON_DIR}/swimfit)
target_include_directories(swimfit_python PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_compile_options(swimfit_python PRIVATE ${SWIMFIT_WARNINGS})
target_link_libraries(swimfit_python PRIVATE swimfit_batch swimfit_report glog::glog)

# The pure-Python part, copied beside the extension whenever it changes.
set(swimfit_python_sources ${PROJECT_SOURCE_DIR}/python/swimfit/__init__.py)
set(swimfit_python_copies)
foreach(src ${swimfit_python_sources})
  get_filename_component(name ${src} NAME)
  set(dst ${SWIMFIT_PYTHON_DIR}/swimfit/${name})
  add_custom_command(OUTPUT ${dst} COMMAND ${CMAKE_COMMAND} -E copy ${src} ${dst} DEPENDS ${src}
                     COMMENT "swimfit python: ${name}")
  list(APPEND swimfit_python_copies ${dst})
endforeach()
add_custom_target(swimfit_python_package ALL DEPENDS ${swimfit_python_copies})
add_dependencies(swimfit_python swimfit_python_package)

# Where `cmake --install` puts the package: the site directory of
# PYTHON_EXECUTABLE for the install prefix (Debian: /usr/local/lib/python3.11/dist-packages
# for /usr/local, /usr/lib/python3/dist-packages for /usr).
if(NOT SWIMFIT_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${PYTHON_EXECUTABLE} -c
            "import sys, sysconfig; p = sys.argv[1]; v = sys.version_info
print(sysconfig.get_path('platlib') if p == '/usr/local' else
      '/usr/lib/python3/dist-packages' if p == '/usr' else
      f'{p}/lib/python{v[0]}.{v[1]}/site-packages')"
            ${CMAKE_INSTALL_PREFIX}
    OUTPUT_VARIABLE swimfit_python_site OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE swimfit_python_rc)
  if(NOT swimfit_python_rc EQUAL 0)
    message(FATAL_ERROR "cannot ask ${PYTHON_EXECUTABLE} for its site directory")
  endif()
  # Relative to the prefix, so that `cmake --install --prefix P` moves it
  # along (P/lib/python3.11/dist-packages) instead of keeping this one.
  string(LENGTH "${CMAKE_INSTALL_PREFIX}/" swimfit_prefix_length)
  string(SUBSTRING "${swimfit_python_site}" 0 ${swimfit_prefix_length} swimfit_site_head)
  if(swimfit_site_head STREQUAL "${CMAKE_INSTALL_PREFIX}/")
    string(SUBSTRING "${swimfit_python_site}" ${swimfit_prefix_length} -1 swimfit_python_site)
  endif()
  set(SWIMFIT_PYTHON_INSTALL_DIR ${swimfit_python_site} CACHE PATH
      "where the swimfit Python package is installed (relative: under the install prefix)")
endif()
install(TARGETS swimfit_python LIBRARY DESTINATION ${SWIMFIT_PYTHON_INSTALL_DIR}/swimfit)
install(FILES ${swimfit_python_sources} DESTINATION ${SWIMFIT_PYTHON_INSTALL_DIR}/swimfit)
