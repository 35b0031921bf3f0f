# Another project that embeds afterglow from source (tests/embed/add_subdirectory.sh).
cmake_minimum_required(VERSION 3.22)
project(afterglow_consumer LANGUAGES CXX)
# What many projects do: every program of theirs in one bin/ folder. afterglow's own
# programs (none are built by default here) must not land in it.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# AFTERGLOW_BINARY: where afterglow's targets are built (the test puts it beside afterglow's
# own build so a compiler cache finds the same relative paths); default: below this build.
if(NOT AFTERGLOW_BINARY)
  set(AFTERGLOW_BINARY afterglow)
endif()
# CONSUMER_CORE_ONLY: a post-processing-only host, afterglow's options left as they are
# (no scene component, so no OpenEXR or tinygltf looked up), with a program that plans a
# graph; else the embedding sample, which writes EXR and so asks for the scene component.
option(CONSUMER_CORE_ONLY "afterglow without its scene component" OFF)
if(NOT CONSUMER_CORE_ONLY)
  set(AFTERGLOW_BUILD_SCENE ON CACHE BOOL "the sample reads and writes EXR" FORCE)
endif()
add_subdirectory(${AFTERGLOW_SOURCE} ${AFTERGLOW_BINARY})
if(CONSUMER_CORE_ONLY)
  add_executable(core-only ${AFTERGLOW_SOURCE}/tests/embed/core_only/main.cpp)
  target_link_libraries(core-only PRIVATE afterglow::engine)
else()
  add_subdirectory(${AFTERGLOW_SOURCE}/samples/embed embed)
endif()
# Reported for the test: what afterglow's options became under add_subdirectory.
foreach(opt AFTERGLOW_BUILD_VIEWER AFTERGLOW_BUILD_SAMPLES AFTERGLOW_SHADER_CHECK
            AFTERGLOW_BUILD_TOOLS AFTERGLOW_BUILD_TESTS AFTERGLOW_BUILD_SCENE)
  message(STATUS "consumer: ${opt}=${${opt}}")
endforeach()
