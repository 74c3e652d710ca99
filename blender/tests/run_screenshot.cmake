# cmake -P run_screenshot.cmake XVFB_RUN BLENDER SCRIPT ZIP OUT PYTHON: runs blender/screenshot.py in
# a fresh Blender (own user folders) under xvfb-run, then checks the picture: the window's size, and
# a viewport that is not empty (the mesh's pixels differ from the background's).
set(xvfb ${CMAKE_ARGV3})
set(blender ${CMAKE_ARGV4})
set(script ${CMAKE_ARGV5})
set(zip ${CMAKE_ARGV6})
set(out ${CMAKE_ARGV7})
set(python ${CMAKE_ARGV8})
file(REMOVE_RECURSE ${out})
file(MAKE_DIRECTORY ${out}/scripts ${out}/config)
set(ENV{BLENDER_USER_SCRIPTS} ${out}/scripts)
set(ENV{BLENDER_USER_CONFIG} ${out}/config)
execute_process(COMMAND ${xvfb} -a -s "-screen 0 1280x720x24" ${blender} --factory-startup --python-use-system-env
                        --python-exit-code 1 --python ${script} -- ${zip} ${out}/blender.png
                RESULT_VARIABLE result TIMEOUT 240)
if(NOT result EQUAL 0 OR NOT EXISTS ${out}/blender.png)
  message(FATAL_ERROR "blender/screenshot.py failed (exit ${result})")
endif()
execute_process(COMMAND ${python} -c "
import sys, numpy as np, wrinkles
image = wrinkles.read_image(sys.argv[1]).astype(float)
assert image.shape[:2] == (720, 1280), image.shape
view = image[80:640, 60:1040]       # the 3D viewport
background = np.median(view.reshape(-1, 3), axis=0)
mesh = np.abs(view - background).sum(axis=2) > 40
assert mesh.mean() > 0.1, 'the viewport shows no mesh (%.3f of it differs from the background)' % mesh.mean()
red = view[..., 0] - view[..., 2]
assert (red[mesh] > 40).mean() > 0.02, 'no compressed (red-tinted) skin in the viewport'
print('blender_screenshot: %.0f %% of the viewport is the sleeve, %.1f %% of it red (compressed)' % (100 * mesh.mean(), 100 * (red[mesh] > 40).mean()))
" ${out}/blender.png RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "the screenshot does not show the add-on's result")
endif()
