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

file(GLOB AG_VIEWER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(afterglow-view ${AG_VIEWER_SOURCES})
target_compile_options(afterglow-view PRIVATE ${AG_WARNINGS})
target_include_directories(afterglow-view PRIVATE ${PROJECT_SOURCE_DIR})
# <imgui.h> and <backends/imgui_impl_*.h> from the imgui include dir (pkg-config).
target_link_libraries(afterglow-view PRIVATE afterglow::engine glfw PkgConfig::AG_IMGUI)
set_target_properties(afterglow-view PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${CMAKE_BINARY_DIR}/bin)
