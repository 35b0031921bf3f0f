# afterglow-view: the sample viewer (docs/viewer.md). Needs GLFW and Debian's libimgui-dev
# (its libimgui.a carries the GLFW and Vulkan backends); skipped with a message without
# them, so a headless build of the engine and CLI still works.
find_package(glfw3 3.3 QUIET)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(AG_IMGUI QUIET IMPORTED_TARGET imgui)
endif()
if(NOT glfw3_FOUND OR NOT AG_IMGUI_FOUND)
  message(STATUS "afterglow-view not built: needs libglfw3-dev and libimgui-dev "
                 "(scripts/install-deps.sh)")
  return()
endif()

# The window-free part (the graph session: config edits, hot reload, save; the frame
# source), a library of its own so tests/viewer can drive it in process.
add_library(afterglow_viewer_core STATIC graph_session.cpp frame_source.cpp pixel_probe.cpp
            edit_history.cpp error_view.cpp graph_edits.cpp swapchain_format.cpp
            ${PROJECT_SOURCE_DIR}/samples/cli/output_encoding.cpp)
target_compile_options(afterglow_viewer_core PRIVATE ${AG_WARNINGS})
target_include_directories(afterglow_viewer_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(afterglow_viewer_core PUBLIC afterglow::engine)

# The CLI's frame patterns and ranges (--input 'beauty.####.exr' --frames A-B), the same
# source file compiled in, so both programs read a sequence alike.
add_executable(afterglow-view main.cpp presenter.cpp record_frames.cpp scopes.cpp overlay.cpp camera_control.cpp
               viewer_args.cpp sequence_player.cpp ${PROJECT_SOURCE_DIR}/samples/cli/frame_range.cpp)
target_compile_options(afterglow-view PRIVATE ${AG_WARNINGS})
# Without --graph the viewer watches the source tree's default.json (hot reload needs a file).
target_compile_definitions(afterglow-view PRIVATE ${AG_SOURCE_DIR_DEFINES})
# <imgui.h> and <backends/imgui_impl_*.h> from the imgui include dir (pkg-config).
target_link_libraries(afterglow-view PRIVATE afterglow_viewer_core glfw PkgConfig::AG_IMGUI)
set_target_properties(afterglow-view PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${CMAKE_BINARY_DIR}/bin)
