#pragma once
// glTF 2.0 scenes (.gltf with external or embedded buffers, and .glb) through tinygltf,
// flattened into a Scene: every mesh primitive of the default scene (scene 0 when none is
// marked) becomes one world-space triangle Mesh.
//
// Read: the node hierarchy (TRS or matrix, parents applied; normals by the inverse
// transpose; mirrored nodes keep their front faces), triangle lists, strips and fans
// (indexed with u8/u16/u32 indices, or not), POSITION, NORMAL (flat normals generated when
// absent), TEXCOORD_0 and _1, sparse accessors, KHR_mesh_quantization's integer attributes,
// metallic-roughness materials with their base colour, metallic-roughness and emissive
// textures (decoded to linear floats: sRGB decode for the colour ones), emissiveFactor
// times KHR_materials_emissive_strength, the first perspective camera node of the scene
// (its world pose, scale removed) and KHR_lights_punctual lights.
// Defaults: with no camera, one that looks down -Z at the bounding box and frames it;
// with no light, a directional light from above and behind the camera.
// Materials also read: normal and occlusion textures, TEXCOORD_1, TANGENT (generated in
// the MikkTSpace convention for normal maps without it, tangents.h), every texture's
// sampler, KHR_texture_transform and alpha modes (MASK with its cutoff; BLEND drawn
// opaque, noted); at most 256 textures and 2^24 texels (docs/scene-input.md).
// Animations when asked for (animation.h). Ignored, each noted in Scene::warnings:
// animations otherwise, skins, morph targets, orthographic cameras and extensions used but
// not required.
//
// Bad input (missing .bin or image files, an index or accessor out of range, NaN or
// infinite positions, a node that is its own ancestor, no scene or no triangles,
// extensionsRequired naming an extension not listed above, a .glb with a wrong header,
// point and line primitives, ...) is an ag::Error (InputData) naming the file and the
// element, e.g. "scene.gltf: meshes[2].primitives[0]: index 9 out of range (8 vertices)
// at indices[5]"; tinygltf's own errors and warnings are part of the message.
#include "engine/scene/animation.h"
#include "engine/scene/scene.h"

#include <string>

namespace ag::scene {

// With `animation`: the file's animations too (every channel of every animation, played
// together; docs/scene-input.md), and the meshes of animated nodes get their own
// Mesh::object. Without, they are ignored with a warning.
Scene load_gltf(const std::string& path, Animation* animation = nullptr);

} // namespace ag::scene
