# The Blender add-on, zipped as Blender's "Install Add-on" takes it (wrinkles_blender/__init__.py), and
# its headless test in Debian's Blender (which runs the system Python, so it imports this build's module).
set(WRINKLES_BLENDER_ZIP ${CMAKE_CURRENT_BINARY_DIR}/wrinkles_blender.zip)
add_custom_command(OUTPUT ${WRINKLES_BLENDER_ZIP}
  COMMAND ${CMAKE_COMMAND} -E tar cf ${WRINKLES_BLENDER_ZIP} --format=zip wrinkles_blender/__init__.py
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/wrinkles_blender/__init__.py
  COMMENT "Zipping the Blender add-on" VERBATIM)
add_custom_target(wrinkles_blender_addon ALL DEPENDS ${WRINKLES_BLENDER_ZIP})
if(WRINKLES_INSTALL)
  install(FILES ${WRINKLES_BLENDER_ZIP} DESTINATION ${CMAKE_INSTALL_DATADIR}/wrinkles/blender)
endif()

if(WRINKLES_BUILD_TESTS AND TARGET wrinkles_cli)
  find_program(WRINKLES_BLENDER blender)
  if(NOT WRINKLES_BLENDER)
    wrinkles_skip("the Blender add-on's test" "no blender on PATH (Debian's blender package)")
  else()
    set(out ${CMAKE_CURRENT_BINARY_DIR}/test-out)
    add_test(NAME blender_addon
             COMMAND ${CMAKE_COMMAND} -E env --unset=BLENDER_SYSTEM_SCRIPTS
                     ${CMAKE_COMMAND} -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_blender.cmake
                     ${WRINKLES_BLENDER} ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_addon.py ${WRINKLES_BLENDER_ZIP}
                     $<TARGET_FILE:wrinkles_cli> ${out})
    set_tests_properties(blender_addon PROPERTIES
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1"
      TIMEOUT 600 RESOURCE_LOCK wrinkles_python_module)
    # The demo's face is made by a script: it still runs, and writes what the demo embeds.
    add_test(NAME blender_make_face
             COMMAND ${CMAKE_COMMAND} -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_make_face.cmake
                     ${WRINKLES_BLENDER} ${PROJECT_SOURCE_DIR}/assets/blender/make_face.py
                     ${PROJECT_SOURCE_DIR}/assets/blender/face $<TARGET_FILE:wrinkles_cli> ${CMAKE_CURRENT_BINARY_DIR}/face-out)
    set_tests_properties(blender_make_face PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1" TIMEOUT 300)
  endif()
endif()

# The README's picture of the add-on, made in Blender's own window under a virtual X display (EEVEE
# on llvmpipe): that it renders, and that the viewport shows the mesh.
find_program(WRINKLES_XVFB_RUN xvfb-run)
if(WRINKLES_BUILD_TESTS AND WRINKLES_BLENDER AND WRINKLES_XVFB_RUN)
  add_test(NAME blender_screenshot
           COMMAND ${CMAKE_COMMAND} -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_screenshot.cmake
                   ${WRINKLES_XVFB_RUN} ${WRINKLES_BLENDER} ${CMAKE_CURRENT_SOURCE_DIR}/screenshot.py ${WRINKLES_BLENDER_ZIP}
                   ${CMAKE_CURRENT_BINARY_DIR}/screenshot-out ${Python_EXECUTABLE})
  set_tests_properties(blender_screenshot PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1" TIMEOUT 300
    RESOURCE_LOCK wrinkles_python_module)
endif()
