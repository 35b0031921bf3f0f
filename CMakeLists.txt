cmake_minimum_required(VERSION 3.22) # Ubuntu 22.04's; nothing newer is used
project(afterglow VERSION 0.1.0 LANGUAGES CXX)

# Paths are PROJECT_*/CMAKE_CURRENT_*, never CMAKE_SOURCE_DIR, so that another project can
# add_subdirectory() this one. Settings that would leak into a parent project apply only
# when this is the top-level project.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# This directory's scope only: under add_subdirectory the programs afterglow builds land in
# its own binary folder, never in a parent's bin/.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
if(PROJECT_IS_TOP_LEVEL)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE RelWithDebInfo)
  endif()
endif()

option(AFTERGLOW_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(AFTERGLOW_BUILD_TOOLS "Build the CLI and the benchmark" ${PROJECT_IS_TOP_LEVEL})
option(AFTERGLOW_INSTALL "Install the library, headers and CMake package" ${PROJECT_IS_TOP_LEVEL})
option(AFTERGLOW_BUILD_VIEWER "Build the sample viewer (GLFW, Dear ImGui)" ${PROJECT_IS_TOP_LEVEL})
option(AFTERGLOW_BUILD_SAMPLES "Build the embedding sample" ${PROJECT_IS_TOP_LEVEL})
option(AFTERGLOW_SHADER_CHECK "Compile every shipped shader with glslangValidator at build time"
       ${PROJECT_IS_TOP_LEVEL})
# afterglow::scene (EXR in and out, glTF scenes) needs OpenEXR and tinygltf; a
# post-processing-only parent neither builds it nor has them looked up. The programs here
# read EXR and glTF, so any of them turns it on.
option(AFTERGLOW_BUILD_SCENE "Build afterglow::scene: EXR and glTF (OpenEXR, tinygltf)"
       ${PROJECT_IS_TOP_LEVEL})
if(NOT AFTERGLOW_BUILD_SCENE AND (AFTERGLOW_BUILD_TESTS OR AFTERGLOW_BUILD_TOOLS OR
                                  AFTERGLOW_BUILD_VIEWER OR AFTERGLOW_BUILD_SAMPLES))
  message(STATUS "afterglow: the tests, tools, viewer and samples read EXR and glTF: "
                 "building afterglow::scene too")
  set(AFTERGLOW_BUILD_SCENE ON)
endif()
include(GNUInstallDirs)

find_package(Vulkan REQUIRED)
find_package(glslang REQUIRED)
find_package(spirv_cross_c_shared REQUIRED) # SPIR-V reflection (engine/vk/spirv_reflect.cpp)
find_package(SPIRV-Tools REQUIRED) # its validator, before reflection
find_package(nlohmann_json 3.11 REQUIRED)
if(AFTERGLOW_BUILD_SCENE)
  find_package(OpenEXR REQUIRED)
  find_package(TinyGLTF REQUIRED)
endif()
find_package(Threads REQUIRED)
if(AFTERGLOW_SHADER_CHECK)
  find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
endif()
# OpenColorIO 2.1+ (optional) runs the ocio node; without it the node reports so when built.
# pkg-config, not find_package: Debian's libopencolorio-dev puts OpenColorIOConfig.cmake in
# /usr/share/cmake/, a folder find_package does not search (and there its prefix resolves to /).
option(AFTERGLOW_OCIO "Build the ocio node with OpenColorIO when it is found" ON)
if(AFTERGLOW_OCIO)
  find_package(PkgConfig QUIET)
  if(PKG_CONFIG_FOUND)
    pkg_check_modules(AG_OCIO QUIET IMPORTED_TARGET OpenColorIO>=2.1)
  endif()
endif()
if(AG_OCIO_FOUND)
  message(STATUS "OpenColorIO ${AG_OCIO_VERSION}: the ocio node is built with it")
else()
  message(NOTICE "OpenColorIO not found: the ocio node will only say afterglow was built "
                 "without it (install libopencolorio-dev and reconfigure)")
endif()

# -Wno-missing-field-initializers: `VkFooInfo info{VK_STRUCTURE_TYPE_FOO}` (sType set, the rest
# zero) is the Vulkan idiom and exactly what we mean.
set(AG_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wno-missing-field-initializers)

# ---- engine library ---------------------------------------------------------------
set(AG_SHADER_DIR ${PROJECT_SOURCE_DIR}/shaders)
set(AG_CONFIG_DIR ${PROJECT_SOURCE_DIR}/graph-configs)
file(GLOB AG_SHADERS CONFIGURE_DEPENDS ${AG_SHADER_DIR}/*.comp ${AG_SHADER_DIR}/*.vert
     ${AG_SHADER_DIR}/*.frag)
file(GLOB AG_SHADER_INCLUDES CONFIGURE_DEPENDS ${AG_SHADER_DIR}/include/*.glsl)
file(GLOB AG_CONFIGS CONFIGURE_DEPENDS ${AG_CONFIG_DIR}/*.json)

# Shaders and shipped configs built into the library (engine/shipped/shipped.h).
function(ag_embed out function base)
  set(names)
  foreach(f ${ARGN})
    file(RELATIVE_PATH rel ${base} ${f})
    list(APPEND names ${rel})
  endforeach()
  string(REPLACE ";" "\\;" names_arg "${names}")
  add_custom_command(OUTPUT ${out}
      COMMAND ${CMAKE_COMMAND} -DOUTPUT=${out} -DBASE=${base} -DFUNCTION=${function}
              "-DFILES=${names}" -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
      DEPENDS ${ARGN} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
      COMMENT "Embedding ${function} from ${base}" VERBATIM)
endfunction()
set(AG_GENERATED ${PROJECT_BINARY_DIR}/generated)
# The per-frame constants' C++ struct, from their one definition in GLSL (generated when
# that file changes: it is a configure dependency).
set(AG_FRAME_MEMBERS ${AG_SHADER_DIR}/include/frame_members.glsl)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${AG_FRAME_MEMBERS})
execute_process(COMMAND ${CMAKE_COMMAND} -DINPUT=${AG_FRAME_MEMBERS}
                        -DOUTPUT=${AG_GENERATED}/afterglow_generated/frame_constants.h
                        -P ${PROJECT_SOURCE_DIR}/cmake/frame_constants.cmake
                RESULT_VARIABLE ag_frame_result)
if(NOT ag_frame_result EQUAL 0)
  message(FATAL_ERROR "cmake/frame_constants.cmake failed on ${AG_FRAME_MEMBERS}")
endif()
ag_embed(${AG_GENERATED}/shipped_shaders.cpp shaders ${AG_SHADER_DIR} ${AG_SHADERS}
         ${AG_SHADER_INCLUDES})
ag_embed(${AG_GENERATED}/shipped_configs.cpp configs ${AG_CONFIG_DIR} ${AG_CONFIGS})

# The library in layers, each a target that links only the layers below it, so an include
# that points up fails to link (cmake/check_layers.cmake checks the includes, folder by
# folder, against the ranks below; docs/architecture.md, "Layers"):
#   core    engine/base (errors, message text), engine/io, engine/shipped, engine/vk,
#           engine/scene, engine/metrics, engine/graph, engine/nodes (the node interface
#           and registry)
#   nodes   passes/: the built-in node types, which turn parameters into passes
#   engine  engine/config (configs built into render graphs), engine/pipeline.*: the API
# afterglow::engine is the one target users link; it brings the layers below.
# Beside them, afterglow::scene: the file readers that need OpenEXR and tinygltf (EXR in
# and out, glTF scenes), so a post-processing-only host links neither (find_package
# COMPONENTS core). In this build tree afterglow::engine brings it too; the installed
# package adds it to afterglow::engine when the scene component is found.
set(AG_SCENE_SOURCES
    ${PROJECT_SOURCE_DIR}/engine/io/exr.cpp ${PROJECT_SOURCE_DIR}/engine/io/exr_header.cpp
    ${PROJECT_SOURCE_DIR}/engine/io/exr_layers.cpp ${PROJECT_SOURCE_DIR}/engine/scene/gltf.cpp
    ${PROJECT_SOURCE_DIR}/engine/scene/gltf_check.cpp)
file(GLOB AG_CORE_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/engine/base/*.cpp ${PROJECT_SOURCE_DIR}/engine/io/*.cpp
     ${PROJECT_SOURCE_DIR}/engine/shipped/*.cpp ${PROJECT_SOURCE_DIR}/engine/vk/*.cpp
     ${PROJECT_SOURCE_DIR}/engine/scene/*.cpp ${PROJECT_SOURCE_DIR}/engine/graph/*.cpp
     ${PROJECT_SOURCE_DIR}/engine/nodes/*.cpp ${PROJECT_SOURCE_DIR}/engine/metrics/*.cpp)
list(REMOVE_ITEM AG_CORE_SOURCES ${AG_SCENE_SOURCES})
file(GLOB AG_NODES_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/passes/*.cpp)
# The ocio node's backend (passes/ocio_backend.h) is a library of its own, with OpenColorIO or
# without (one error), so afterglow::nodes never links OpenColorIO itself: an installed
# package's core gets the one without, and COMPONENTS ocio swaps in the real one.
set(AG_OCIO_SOURCES ${PROJECT_SOURCE_DIR}/passes/ocio_backend.cpp
    ${PROJECT_SOURCE_DIR}/passes/ocio_shader.cpp)
list(REMOVE_ITEM AG_NODES_SOURCES ${AG_OCIO_SOURCES} ${PROJECT_SOURCE_DIR}/passes/ocio_absent.cpp)
# The node types passes/ defines, found by their definitions (`NodeType <name>_node() {` at
# the start of a line), so a node's own file registers it (passes/registry.cpp). Found when
# CMake configures: a new file under passes/ reconfigures through the glob above.
set(AG_NODE_TYPE_LIST "")
foreach(src ${AG_NODES_SOURCES})
  file(STRINGS ${src} defs REGEX "^NodeType [a-z0-9_]+_node\\(\\) {")
  foreach(d ${defs})
    string(REGEX REPLACE "^NodeType ([a-z0-9_]+_node)\\(\\).*" "AG_NODE_TYPE(\\1)\n" line "${d}")
    string(APPEND AG_NODE_TYPE_LIST "${line}")
  endforeach()
endforeach()
file(CONFIGURE OUTPUT ${AG_GENERATED}/afterglow_generated/node_types.inc
     CONTENT "// Generated by CMakeLists.txt from passes/*.cpp: one line a node type.\n${AG_NODE_TYPE_LIST}")
file(GLOB AG_ENGINE_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/engine/*.cpp ${PROJECT_SOURCE_DIR}/engine/config/*.cpp)
add_library(afterglow_core STATIC ${AG_CORE_SOURCES} ${AG_GENERATED}/shipped_shaders.cpp
            ${AG_GENERATED}/shipped_configs.cpp)
add_library(afterglow_nodes STATIC ${AG_NODES_SOURCES})
add_library(afterglow_engine STATIC ${AG_ENGINE_SOURCES})
if(AFTERGLOW_BUILD_SCENE)
  add_library(afterglow_scene STATIC ${AG_SCENE_SOURCES})
  add_library(afterglow::scene ALIAS afterglow_scene)
  set_target_properties(afterglow_scene PROPERTIES EXPORT_NAME scene OUTPUT_NAME afterglow_scene)
endif()
add_library(afterglow::core ALIAS afterglow_core)
add_library(afterglow::nodes ALIAS afterglow_nodes)
add_library(afterglow::engine ALIAS afterglow_engine)
set_target_properties(afterglow_core PROPERTIES EXPORT_NAME core OUTPUT_NAME afterglow_core)
set_target_properties(afterglow_nodes PROPERTIES EXPORT_NAME nodes OUTPUT_NAME afterglow_nodes)
set_target_properties(afterglow_engine PROPERTIES EXPORT_NAME engine OUTPUT_NAME afterglow)
foreach(layer afterglow_core afterglow_nodes afterglow_engine)
  target_compile_options(${layer} PRIVATE ${AG_WARNINGS})
endforeach()
target_include_directories(afterglow_core PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<BUILD_INTERFACE:${AG_GENERATED}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/afterglow>)
target_include_directories(afterglow_core SYSTEM PRIVATE /usr/include/stb)
target_link_libraries(afterglow_nodes PUBLIC afterglow_core)
add_library(afterglow_ocio_absent STATIC ${PROJECT_SOURCE_DIR}/passes/ocio_absent.cpp)
set_target_properties(afterglow_ocio_absent PROPERTIES EXPORT_NAME ocio_absent)
target_link_libraries(afterglow_ocio_absent PRIVATE afterglow_core)
set(AG_OCIO_BACKEND afterglow_ocio_absent)
if(AG_OCIO_FOUND)
  add_library(afterglow_ocio STATIC ${AG_OCIO_SOURCES})
  set_target_properties(afterglow_ocio PROPERTIES EXPORT_NAME ocio)
  target_link_libraries(afterglow_ocio PUBLIC afterglow_core PRIVATE PkgConfig::AG_OCIO)
  set(AG_OCIO_BACKEND afterglow_ocio)
endif()
target_compile_options(${AG_OCIO_BACKEND} PRIVATE ${AG_WARNINGS})
target_link_libraries(afterglow_nodes PRIVATE $<BUILD_INTERFACE:${AG_OCIO_BACKEND}>
                      $<INSTALL_INTERFACE:afterglow::ocio_absent>)
target_link_libraries(afterglow_engine PUBLIC afterglow_nodes)
if(AFTERGLOW_BUILD_SCENE)
  target_compile_options(afterglow_scene PRIVATE ${AG_WARNINGS})
  target_link_libraries(afterglow_engine PUBLIC $<BUILD_INTERFACE:afterglow_scene>)
  target_include_directories(afterglow_scene SYSTEM PRIVATE /usr/include/stb)
  target_link_libraries(afterglow_scene PUBLIC afterglow_core
      PRIVATE OpenEXR::OpenEXR Threads::Threads TinyGLTF::TinyGLTF)
endif()
# The source tree's configs, for the tests and tools of this build only (never installed:
# an installed program uses the shipped copies).
set(AG_SOURCE_DIR_DEFINES AG_SOURCE_SHADER_DIR="${AG_SHADER_DIR}"
    AG_SOURCE_CONFIG_DIR="${AG_CONFIG_DIR}")
target_link_libraries(afterglow_core PUBLIC Vulkan::Vulkan nlohmann_json::nlohmann_json
    PRIVATE glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits
            spirv-cross-c-shared SPIRV-Tools-static Threads::Threads)

# ---- SPIR-V compiled at build time and linked in (engine/vk/embedded_spirv.h) --------
# samples/spirv_table plans every shipped config (no device) and compiles the shaders the
# plans use (2-3 s). It links the library without the table it writes (AG_SPIRV_TOOL
# drops afterglow_spirv from its link; it brings an empty one).
add_executable(afterglow_spirv_table ${PROJECT_SOURCE_DIR}/samples/spirv_table/main.cpp
               ${PROJECT_SOURCE_DIR}/samples/spirv_table/no_table.cpp)
set_target_properties(afterglow_spirv_table PROPERTIES AG_SPIRV_TOOL ON)
target_compile_options(afterglow_spirv_table PRIVATE ${AG_WARNINGS})
target_link_libraries(afterglow_spirv_table PRIVATE afterglow_engine)
set(AG_SPIRV_TABLE ${AG_GENERATED}/embedded_spirv.cpp)
# Everything the configs name (LUTs, OpenColorIO configs) as well.
file(GLOB_RECURSE AG_CONFIG_FILES CONFIGURE_DEPENDS ${AG_CONFIG_DIR}/*)
add_custom_command(OUTPUT ${AG_GENERATED}/embedded_spirv.stamp BYPRODUCTS ${AG_SPIRV_TABLE}
    # Under `make test-sanitize` the tool is instrumented too: what glslang keeps until exit
    # is the tests' business (their LeakSanitizer suppressions), not a build failure.
    COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=0
            $<TARGET_FILE:afterglow_spirv_table> ${AG_CONFIG_DIR} ${AG_SPIRV_TABLE}
    COMMAND ${CMAKE_COMMAND} -E touch ${AG_GENERATED}/embedded_spirv.stamp
    DEPENDS afterglow_spirv_table ${AG_CONFIG_FILES}
    COMMENT "Compiling the shipped graphs' shaders into the library" VERBATIM)
# The stamp (touched each run) carries the dependency; the table is rewritten only when it
# changes, so an engine change that leaves the shaders alone recompiles no table.
add_library(afterglow_spirv STATIC ${AG_SPIRV_TABLE} ${AG_GENERATED}/embedded_spirv.stamp)
set_target_properties(afterglow_spirv PROPERTIES EXPORT_NAME spirv OUTPUT_NAME afterglow_spirv)
target_include_directories(afterglow_spirv PRIVATE ${PROJECT_SOURCE_DIR})
# Evaluated for the program that links (the head target): the libraries between it and the
# core depend on no table, the tool gets none.
set(AG_NOT_TOOL "$<NOT:$<BOOL:$<TARGET_PROPERTY:AG_SPIRV_TOOL>>>")
set(AG_LINKS "$<NOT:$<STREQUAL:$<TARGET_PROPERTY:TYPE>,STATIC_LIBRARY>>")
target_link_libraries(afterglow_core INTERFACE
    "$<BUILD_INTERFACE:$<$<AND:${AG_NOT_TOOL},${AG_LINKS}>:afterglow_spirv>>"
    "$<INSTALL_INTERFACE:afterglow::spirv>")

# ---- build-time shader check: every shipped shader must compile -------------------
if(AFTERGLOW_SHADER_CHECK)
set(AG_SPV_STAMPS)
# The executor defines AG_FMT_<name> per named image use (AG_FMT_<i> for a pass not yet
# bound by name); check with a plausible format for every name the shaders spell.
set(AG_FMT_DEFINES)
foreach(i RANGE 0 11)
  list(APPEND AG_FMT_DEFINES -DAG_FMT_${i}=rgba16f)
endforeach()
foreach(src ${AG_SHADERS} ${AG_SHADER_INCLUDES})
  file(STRINGS ${src} fmt_lines REGEX "AG_FMT_[A-Za-z_][A-Za-z0-9_]*")
  string(REGEX MATCHALL "AG_FMT_[A-Za-z_][A-Za-z0-9_]*" fmt_names "${fmt_lines}")
  foreach(f ${fmt_names})
    list(APPEND AG_FMT_DEFINES -D${f}=rgba16f)
  endforeach()
endforeach()
list(REMOVE_DUPLICATES AG_FMT_DEFINES)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${AG_SHADERS} ${AG_SHADER_INCLUDES})
foreach(src ${AG_SHADERS})
  get_filename_component(name ${src} NAME)
  set(out ${PROJECT_BINARY_DIR}/shader-check/${name}.spv)
  add_custom_command(OUTPUT ${out}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/shader-check
      COMMAND ${GLSLANG_VALIDATOR} --quiet --target-env vulkan1.3
              -I${AG_SHADER_DIR}/include ${AG_FMT_DEFINES} -o ${out} ${src}
      DEPENDS ${src} ${AG_SHADER_INCLUDES}
      COMMENT "Checking shader ${name}" VERBATIM)
  list(APPEND AG_SPV_STAMPS ${out})
endforeach()
add_custom_target(afterglow_shader_check ALL DEPENDS ${AG_SPV_STAMPS})
add_dependencies(afterglow_core afterglow_shader_check)
endif()

if(AFTERGLOW_BUILD_TOOLS OR AFTERGLOW_BUILD_TESTS)
  # ---- the CLI --------------------------------------------------------------------
  file(GLOB AG_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/samples/cli/*.cpp)
  add_executable(afterglow ${AG_CLI_SOURCES})
  target_compile_options(afterglow PRIVATE ${AG_WARNINGS})
  target_compile_definitions(afterglow PRIVATE ${AG_SOURCE_DIR_DEFINES})
  target_link_libraries(afterglow PRIVATE afterglow::engine)
endif()
# ---- the embedding sample (a host program; samples/embed); the tests run it ----------
if(AFTERGLOW_BUILD_SAMPLES OR AFTERGLOW_BUILD_TESTS)
  add_subdirectory(samples/embed)
endif()

# ---- the sample viewer (a window; GLFW + Dear ImGui) --------------------------------
if(AFTERGLOW_BUILD_VIEWER)
  add_subdirectory(samples/viewer)
endif()

if(AFTERGLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(AFTERGLOW_BUILD_TOOLS)
  # ---- the speed-against-error benchmark (a program, not a test) -------------------
  file(GLOB AG_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/samples/bench/*.cpp)
  add_executable(afterglow-bench ${AG_BENCH_SOURCES} tests/support/raytracer.cpp
                 tests/support/fog_truth.cpp tests/support/texture_sampler.cpp)
  target_compile_options(afterglow-bench PRIVATE ${AG_WARNINGS})
  target_compile_definitions(afterglow-bench PRIVATE ${AG_SOURCE_DIR_DEFINES})
  target_include_directories(afterglow-bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(afterglow-bench PRIVATE afterglow::engine)
  if(TARGET afterglow_ocio) # the ocio rows' truth: OpenColorIO's CPU processor
    target_link_libraries(afterglow-bench PRIVATE PkgConfig::AG_OCIO)
    set_source_files_properties(${PROJECT_SOURCE_DIR}/samples/bench/rows_ocio.cpp PROPERTIES
                                COMPILE_DEFINITIONS AG_HAVE_OCIO=1)
  endif()
endif()

if(AFTERGLOW_INSTALL)
  include(cmake/install.cmake)
endif()
