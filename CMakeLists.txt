cmake_minimum_required(VERSION 3.25)
project(afterglow VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(AFTERGLOW_BUILD_TESTS "Build the tests" ON)

find_package(Vulkan REQUIRED)
find_package(glslang REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(Threads REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

# -Wno-missing-field-initializers: `VkFooInfo info{VK_STRUCTURE_TYPE_FOO}` (sType set, the rest
# zero) is the Vulkan idiom and exactly what we mean.
set(AG_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wno-missing-field-initializers)

# ---- engine library ---------------------------------------------------------------
file(GLOB AG_ENGINE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/engine/*.cpp ${CMAKE_SOURCE_DIR}/engine/*/*.cpp
     ${CMAKE_SOURCE_DIR}/passes/*.cpp)
add_library(afterglow_engine STATIC ${AG_ENGINE_SOURCES})
add_library(afterglow::engine ALIAS afterglow_engine)
target_include_directories(afterglow_engine PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:include/afterglow>)
target_include_directories(afterglow_engine SYSTEM PRIVATE /usr/include/stb)
target_compile_options(afterglow_engine PRIVATE ${AG_WARNINGS})
target_compile_definitions(afterglow_engine PUBLIC
    AG_SOURCE_SHADER_DIR="${CMAKE_SOURCE_DIR}/shaders"
    AG_SOURCE_CONFIG_DIR="${CMAKE_SOURCE_DIR}/graph-configs")
target_link_libraries(afterglow_engine PUBLIC Vulkan::Vulkan nlohmann_json::nlohmann_json
    PRIVATE glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits
            OpenEXR::OpenEXR Threads::Threads TinyGLTF::TinyGLTF)

# ---- build-time shader check: every shipped shader must compile -------------------
file(GLOB AG_SHADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.comp
     ${CMAKE_SOURCE_DIR}/shaders/*.vert ${CMAKE_SOURCE_DIR}/shaders/*.frag)
file(GLOB AG_SHADER_INCLUDES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/include/*.glsl)
set(AG_SPV_STAMPS)
# The executor defines AG_FMT_<binding> per image binding; check with a plausible format.
set(AG_FMT_DEFINES)
foreach(i RANGE 0 11)
  list(APPEND AG_FMT_DEFINES -DAG_FMT_${i}=rgba16f)
endforeach()
foreach(src ${AG_SHADERS})
  get_filename_component(name ${src} NAME)
  set(out ${CMAKE_BINARY_DIR}/shader-check/${name}.spv)
  add_custom_command(OUTPUT ${out}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/shader-check
      COMMAND ${GLSLANG_VALIDATOR} --quiet --target-env vulkan1.3
              -I${CMAKE_SOURCE_DIR}/shaders/include ${AG_FMT_DEFINES} -o ${out} ${src}
      DEPENDS ${src} ${AG_SHADER_INCLUDES}
      COMMENT "Checking shader ${name}" VERBATIM)
  list(APPEND AG_SPV_STAMPS ${out})
endforeach()
add_custom_target(afterglow_shader_check ALL DEPENDS ${AG_SPV_STAMPS})
add_dependencies(afterglow_engine afterglow_shader_check)

# ---- the CLI ----------------------------------------------------------------------
add_executable(afterglow samples/cli/main.cpp samples/cli/lut_commands.cpp)
target_compile_options(afterglow PRIVATE ${AG_WARNINGS})
target_link_libraries(afterglow PRIVATE afterglow::engine)

# ---- the sample viewer (a window; GLFW + Dear ImGui) --------------------------------
add_subdirectory(samples/viewer)

if(AFTERGLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- the speed-against-error benchmark (a program, not a test) ---------------------
file(GLOB AG_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/samples/bench/*.cpp)
add_executable(afterglow-bench ${AG_BENCH_SOURCES} tests/support/raytracer.cpp)
target_compile_options(afterglow-bench PRIVATE ${AG_WARNINGS})
target_include_directories(afterglow-bench PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(afterglow-bench PRIVATE afterglow::engine)
