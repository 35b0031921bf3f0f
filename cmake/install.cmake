# `cmake --install`: the engine library, its headers, the CLI (when built), the shipped graph
# configs with their LUTs (the library carries its own copies of the configs and shaders; these
# are for reading and for configs that name a LUT file), and the CMake package
# afterglowConfig.cmake + afterglowConfigVersion.cmake in two components, each its own export
# set so a host that asks for one does not need the other's dependencies:
#   core   afterglow::engine with the layers below it (afterglow::nodes, afterglow::core):
#          post-processing on the host's images; Vulkan, glslang, SPIRV-Cross/-Tools, json;
#          afterglow::spirv, the shipped graphs' SPIR-V (engine/vk/embedded_spirv.h)
#   scene  afterglow::scene: EXR in and out, glTF scenes; adds OpenEXR and tinygltf
include(CMakePackageConfigHelpers)

set(AG_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/afterglow)

install(TARGETS afterglow_core afterglow_nodes afterglow_engine afterglow_ocio_absent
                afterglow_spirv EXPORT afterglowCoreTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
set(AG_PACKAGE_HAS_SCENE FALSE) # AFTERGLOW_BUILD_SCENE
if(TARGET afterglow_scene)
  set(AG_PACKAGE_HAS_SCENE TRUE)
  install(TARGETS afterglow_scene EXPORT afterglowSceneTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endif()
# The public headers keep their layout: #include "engine/pipeline.h" etc.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/engine ${PROJECT_SOURCE_DIR}/passes
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/afterglow
        FILES_MATCHING PATTERN "*.h" PATTERN "*_impl.h" EXCLUDE)
install(FILES ${AG_GENERATED}/afterglow_generated/frame_constants.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/afterglow/afterglow_generated)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/graph-configs/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/afterglow/graph-configs)
if(TARGET afterglow)
  install(TARGETS afterglow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# ocio: afterglow::ocio, the ocio node's OpenColorIO backend (only when built with it).
set(AG_PACKAGE_HAS_OCIO FALSE)
if(TARGET afterglow_ocio)
  set(AG_PACKAGE_HAS_OCIO TRUE)
  install(TARGETS afterglow_ocio EXPORT afterglowOcioTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT afterglowOcioTargets NAMESPACE afterglow:: FILE afterglowOcioTargets.cmake
          DESTINATION ${AG_CMAKE_DIR})
endif()
install(EXPORT afterglowCoreTargets NAMESPACE afterglow:: FILE afterglowCoreTargets.cmake
        DESTINATION ${AG_CMAKE_DIR})
if(AG_PACKAGE_HAS_SCENE)
  install(EXPORT afterglowSceneTargets NAMESPACE afterglow:: FILE afterglowSceneTargets.cmake
          DESTINATION ${AG_CMAKE_DIR})
endif()
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/afterglowConfig.cmake.in
    ${PROJECT_BINARY_DIR}/afterglowConfig.cmake INSTALL_DESTINATION ${AG_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/afterglowConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/afterglowConfig.cmake
              ${PROJECT_BINARY_DIR}/afterglowConfigVersion.cmake
        DESTINATION ${AG_CMAKE_DIR})
