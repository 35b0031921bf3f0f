# afterglow-view's tests: they run the viewer under xvfb-run (a virtual X display) on
# lavapipe with validation and synchronisation validation. Without xvfb-run they fail
# rather than skip (scripts/install-deps.sh installs xvfb).
if(NOT TARGET afterglow-view)
  return()
endif()
find_program(AG_XVFB_RUN xvfb-run)
if(NOT AG_XVFB_RUN)
  message(WARNING "xvfb-run not found: the viewer tests will fail (apt-get install xvfb xauth)")
  set(AG_XVFB_RUN "")
endif()
add_executable(afterglow_viewer_tests test_viewer.cpp test_graph_session.cpp)
target_compile_options(afterglow_viewer_tests PRIVATE ${AG_WARNINGS})
target_include_directories(afterglow_viewer_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(afterglow_viewer_tests PRIVATE afterglow_viewer_core GTest::gtest
                      GTest::gtest_main)
target_compile_definitions(afterglow_viewer_tests PRIVATE
    AG_CLI_PATH="$<TARGET_FILE:afterglow>" AG_VIEWER_PATH="$<TARGET_FILE:afterglow-view>"
    AG_XVFB_RUN="${AG_XVFB_RUN}" AG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(afterglow_viewer_tests afterglow afterglow-view)
# The environment goes in front of the command (tests/CMakeLists.txt says why); the tests
# also pass --validation to the viewer, which turns synchronisation validation on itself.
# Without the submit-time part: validation layers 1.3.239 crash inside vkDeviceWaitIdle of
# the presenting device when VALIDATION_CHECK_ENABLE_SYNCHRONIZATION_VALIDATION_QUEUE_SUBMIT
# is on (seen 2026-12-17, SIGSEGV in libVkLayer_khronos_validation.so; the same run
# without it is clean).
set(AG_VIEWER_TEST_ENV ${AG_TEST_ENV})
list(FILTER AG_VIEWER_TEST_ENV EXCLUDE REGEX "^VK_LAYER_ENABLES=")
set_target_properties(afterglow_viewer_tests PROPERTIES CROSSCOMPILING_EMULATOR
                      "/usr/bin/env;${AG_VIEWER_TEST_ENV}")
gtest_discover_tests(afterglow_viewer_tests PROPERTIES TIMEOUT 300 DISCOVERY_TIMEOUT 60)
