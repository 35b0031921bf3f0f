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
# also pass --validation to the viewer themselves.
set_target_properties(afterglow_viewer_tests PROPERTIES CROSSCOMPILING_EMULATOR "${AG_TEST_LAUNCHER}")
gtest_discover_tests(afterglow_viewer_tests PROPERTIES TIMEOUT 300 DISCOVERY_TIMEOUT 60)
