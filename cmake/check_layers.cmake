# The library's layers (CMakeLists.txt): core (engine/graph, vk, io, scene, shipped) <- nodes
# (passes/) <- engine (engine/config, engine/pipeline). No file includes a layer above its
# own. Run: cmake -DROOT=<source dir> -P cmake/check_layers.cmake (a ctest, `layers`).
# Header-only text helpers under engine/config (echo.h, json_messages.h, json_depth.h) are
# used by core's file readers and count as core.
set(core_dirs engine/graph engine/vk engine/io engine/scene engine/shipped)
set(core_ok "engine/config/echo.h|engine/config/json_messages.h|engine/config/json_depth.h")
set(bad 0)
function(check dir forbidden)
  file(GLOB files ${ROOT}/${dir}/*.h ${ROOT}/${dir}/*.cpp)
  foreach(f ${files})
    file(STRINGS ${f} lines REGEX "^#include \"")
    foreach(l ${lines})
      string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" inc "${l}")
      if(inc MATCHES "${forbidden}" AND NOT inc MATCHES "^(${core_ok})$")
        file(RELATIVE_PATH rel ${ROOT} ${f})
        message(SEND_ERROR "${rel} includes ${inc}, a layer above its own")
      endif()
    endforeach()
  endforeach()
endfunction()
foreach(d ${core_dirs})
  check(${d} "^(passes/|engine/config/|engine/pipeline)")
endforeach()
check(passes "^(engine/config/|engine/pipeline)")
