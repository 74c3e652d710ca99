# `pip install --no-build-isolation .` as a user runs it, offline, into a folder of its own:
#   cmake -P pip_install.cmake PYTHON SOURCE BUILD OUT VERSION
# BUILD is this build folder (WRINKLES_CMAKE_BUILD_DIR: the module is not compiled twice); setuptools'
# files go under OUT, so the source tree is left as it was. Then the installed package is imported from
# OUT alone and must compute, carry its stubs, and report the project's version.
set(python ${CMAKE_ARGV3})
set(source ${CMAKE_ARGV4})
set(build ${CMAKE_ARGV5})
set(out ${CMAKE_ARGV6})
set(version ${CMAKE_ARGV7})
file(REMOVE_RECURSE ${out})
file(MAKE_DIRECTORY ${out}/setuptools)
set(ENV{WRINKLES_CMAKE_BUILD_DIR} ${build})
set(ENV{WRINKLES_SETUPTOOLS_DIR} ${out}/setuptools)
set(ENV{PIP_NO_INDEX} 1)
set(ENV{PIP_DISABLE_PIP_VERSION_CHECK} 1)
execute_process(COMMAND ${python} -m pip install --no-build-isolation --no-deps --target ${out}/site ${source}
                RESULT_VARIABLE result OUTPUT_VARIABLE log ERROR_VARIABLE log)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "pip install failed (exit ${result}):\n${log}")
endif()
unset(ENV{PYTHONPATH})
execute_process(
  COMMAND ${python} -c [=[
import importlib.metadata, os, sys
site = sys.argv[1]
sys.path.insert(0, site)
import numpy as np
import wrinkles
assert os.path.realpath(wrinkles.__file__).startswith(os.path.realpath(site)), wrinkles.__file__
assert os.path.exists(os.path.join(site, "wrinkles", "__init__.pyi")) and os.path.exists(os.path.join(site, "wrinkles", "py.typed"))
dist = [d for d in importlib.metadata.distributions(path=[site]) if d.metadata["Name"] == "wrinkles"]
assert len(dist) == 1 and dist[0].version == sys.argv[2], [(d.metadata["Name"], d.version) for d in dist]
p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
w = wrinkles.Topology(p, np.array([[0, 1, 2]], np.uint32)).weights(p * np.float32(0.5))
assert np.allclose(w, 0.75), w  # a quarter of the area: 1 - 1/4
print("pip install: wrinkles", dist[0].version, "imports from", site, "and computes")
]=] ${out}/site ${version}
  RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "the pip-installed package did not import or compute (exit ${result})")
endif()
