# Runs test_addon.py in a fresh Blender with its own empty user folders (the add-on is installed
# there, not into the user's Blender): cmake -P run_blender.cmake BLENDER SCRIPT ZIP CLI OUT
set(blender ${CMAKE_ARGV3})
set(script ${CMAKE_ARGV4})
set(zip ${CMAKE_ARGV5})
set(cli ${CMAKE_ARGV6})
set(out ${CMAKE_ARGV7})
file(REMOVE_RECURSE ${out})
file(MAKE_DIRECTORY ${out}/scripts ${out}/config)
set(ENV{BLENDER_USER_SCRIPTS} ${out}/scripts)
set(ENV{BLENDER_USER_CONFIG} ${out}/config)
execute_process(COMMAND ${blender} -b --factory-startup --python-use-system-env --python-exit-code 1 --python ${script}
                        -- ${zip} ${cli} ${out}
                RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "the Blender add-on test failed (exit ${result})")
endif()
