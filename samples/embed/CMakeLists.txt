# The embedding sample: a host program on its own device. Builds three ways: inside
# afterglow's build (the target afterglow::engine exists), in a project that
# add_subdirectory()s afterglow first, or alone against an installed package:
#   cmake -S samples/embed -B build-embed -DCMAKE_PREFIX_PATH=<afterglow install prefix>
cmake_minimum_required(VERSION 3.25)
project(afterglow_embed_sample LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT TARGET afterglow::engine)
  find_package(afterglow 0.1 REQUIRED)
endif()
add_executable(afterglow-embed main.cpp)
target_link_libraries(afterglow-embed PRIVATE afterglow::engine)
if(DEFINED AG_WARNINGS) # inside afterglow's own build: its warning set
  target_compile_options(afterglow-embed PRIVATE ${AG_WARNINGS})
endif()
