# The library's layers, folder by folder (CMakeLists.txt, docs/architecture.md "Layers"):
# a file may include a project header of its own folder or of a folder of a lower rank,
# nothing else. Every folder holding library code has a rank here: a new folder must be
# placed before its includes pass. No exceptions by file name.
# Run: cmake -DROOT=<source dir> -P cmake/check_layers.cmake (a ctest, `layers`).
set(ranks
    "engine/base=0"     # errors, message text: includes nothing of the project
    "engine/io=1"       # files: EXR, PNG, .cube, capped reads
    "engine/shipped=1"  # the built-in shaders and configs
    "engine/vk=2"       # the device, shader compilation
    "engine/scene=2"    # glTF, cameras, the demo scene
    "engine/metrics=2"  # image error metrics: CIEDE2000, SSIM, FLIP
    "engine/graph=3"    # render graphs: description, compiler, plan, verifier, executor
    "engine/nodes=4"    # the node interface and registry (filled by passes/)
    "passes=5"          # the built-in node types
    "engine/config=6"   # graph configs → render graphs, against a registry
    "engine=7")         # engine/pipeline.*: the API on top
function(rank_of dir out)
  set(r -1)
  foreach(e ${ranks})
    string(REGEX MATCH "^([^=]+)=([0-9]+)$" _ "${e}")
    if(CMAKE_MATCH_1 STREQUAL dir)
      set(r ${CMAKE_MATCH_2})
    endif()
  endforeach()
  set(${out} ${r} PARENT_SCOPE)
endfunction()

set(checked 0)
set(bad 0)
file(GLOB_RECURSE files RELATIVE ${ROOT} ${ROOT}/engine/*.h ${ROOT}/engine/*.cpp
     ${ROOT}/passes/*.h ${ROOT}/passes/*.cpp)
foreach(rel ${files})
  get_filename_component(dir ${rel} DIRECTORY)
  rank_of(${dir} own)
  if(own EQUAL -1)
    message(SEND_ERROR "${rel}: folder ${dir} has no rank in cmake/check_layers.cmake")
    math(EXPR bad "${bad} + 1")
    continue()
  endif()
  file(STRINGS ${ROOT}/${rel} lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
  foreach(l ${lines})
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\".*" "\\1" inc "${l}")
    if(NOT inc MATCHES "^(engine|passes)/")
      continue()
    endif()
    math(EXPR checked "${checked} + 1")
    get_filename_component(inc_dir ${inc} DIRECTORY)
    if(inc_dir STREQUAL dir)
      continue()
    endif()
    rank_of(${inc_dir} theirs)
    if(theirs EQUAL -1 OR NOT theirs LESS own)
      message(SEND_ERROR "${rel} (layer ${dir}, rank ${own}) includes ${inc} (rank ${theirs}): "
                         "a layer may include only layers below its own")
      math(EXPR bad "${bad} + 1")
    endif()
  endforeach()
endforeach()
message(STATUS "layers: ${checked} project includes checked, ${bad} pointing up or sideways")
