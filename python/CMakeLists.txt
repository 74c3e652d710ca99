# The Python module: wrinkles/ (pure Python and stubs) around the compiled wrinkles._wrinkles,
# assembled in this build folder as an importable package (PYTHONPATH=<build>/python).
pybind11_add_module(wrinkles_python MODULE module.cpp)
set_target_properties(wrinkles_python PROPERTIES OUTPUT_NAME _wrinkles
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/wrinkles)
target_link_libraries(wrinkles_python PRIVATE wrinkles::core wrinkles::io wrinkles_character wrinkles_warnings)
# Static libraries inside a shared module: position-independent code.
set_target_properties(wrinkles_core wrinkles_io wrinkles_character PROPERTIES POSITION_INDEPENDENT_CODE ON)
set(WRINKLES_PYTHON_FILES wrinkles/__init__.py wrinkles/__init__.pyi wrinkles/py.typed)
foreach(f ${WRINKLES_PYTHON_FILES})
  add_custom_command(TARGET wrinkles_python POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${CMAKE_CURRENT_BINARY_DIR}/${f})
endforeach()

if(WRINKLES_INSTALL)
  # The prefix's folder for this Python: lib/python3.X/dist-packages on Debian (its python3 reads
  # /usr/local/lib/python3.X/dist-packages), lib/python3.X/site-packages elsewhere.
  if(NOT DEFINED WRINKLES_PYTHON_INSTALL_DIR)
    execute_process(COMMAND ${Python_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib'))"
                    OUTPUT_VARIABLE wrinkles_platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
    set(wrinkles_packages site-packages)
    if(wrinkles_platlib MATCHES "dist-packages")
      set(wrinkles_packages dist-packages)
    endif()
    set(WRINKLES_PYTHON_INSTALL_DIR lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/${wrinkles_packages}
        CACHE PATH "Where `cmake --install` puts the Python package, relative to the prefix")
  endif()
  install(TARGETS wrinkles_python LIBRARY DESTINATION ${WRINKLES_PYTHON_INSTALL_DIR}/wrinkles)
  install(FILES ${WRINKLES_PYTHON_FILES} DESTINATION ${WRINKLES_PYTHON_INSTALL_DIR}/wrinkles)
endif()

# pytest (Debian's python3-pytest and python3-numpy) through CTest: the module against the tool.
if(WRINKLES_BUILD_TESTS AND TARGET wrinkles_cli)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE wrinkles_no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(wrinkles_no_pytest)
    wrinkles_skip("the Python tests" "${Python_EXECUTABLE} has no pytest or numpy (python3-pytest, python3-numpy)")
  else()
    add_test(NAME python_tests
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python_tests PROPERTIES ENVIRONMENT
      "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};WRINKLES_CLI=$<TARGET_FILE:wrinkles_cli>;WRINKLES_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1"
      RESOURCE_LOCK wrinkles_python_module)
  endif()
  # pip install --no-build-isolation . (pyproject.toml, setup.py), offline, in this build folder.
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import setuptools, wheel, pip" RESULT_VARIABLE wrinkles_no_pip OUTPUT_QUIET ERROR_QUIET)
  if(wrinkles_no_pip)
    wrinkles_skip("the pip install test" "${Python_EXECUTABLE} has no pip, setuptools or wheel (python3-pip, python3-setuptools, python3-wheel)")
  else()
    add_test(NAME python_pip_install
             COMMAND ${CMAKE_COMMAND} -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/pip_install.cmake ${Python_EXECUTABLE}
                     ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/pip-install ${PROJECT_VERSION})
    # It runs `cmake --build` on this build folder, which relinks the module if anything is out of date:
    # no test that imports the module runs meanwhile.
    set_tests_properties(python_pip_install PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1" TIMEOUT 600
                         RESOURCE_LOCK wrinkles_python_module)
  endif()
endif()
