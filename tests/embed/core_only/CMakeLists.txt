# A post-processing-only host against the installed package (tests/embed/find_package.sh):
# COMPONENTS core, so neither OpenEXR nor tinygltf is looked for or linked.
cmake_minimum_required(VERSION 3.22)
project(afterglow_core_only LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(AFTERGLOW_COMPONENTS core CACHE STRING "the components to ask for")
find_package(afterglow 0.1 REQUIRED COMPONENTS ${AFTERGLOW_COMPONENTS})
add_executable(core-only main.cpp)
target_link_libraries(core-only PRIVATE afterglow::engine)
