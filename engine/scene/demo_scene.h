#pragma once
// The built-in demo scene, generated in code (no file), the same on every call: what
// `afterglow run` renders with neither --input nor --scene.
//
// A courtyard seen from 1.2 m up, looking slightly down -Z, built to give every effect of
// the default graph something to work on:
//   - a checkered floor (two materials, 1 m tiles) from 1 m in front of the camera to 30 m
//     away, with open sky above and beyond it (nothing hit: infinite depth);
//   - boxes and tessellated spheres close together and resting on the floor (contact
//     shadows for ambient occlusion), near (~2 m), at the focus (~5 m) and far (~15-30 m)
//     for depth of field;
//   - a polished metal plate on the floor and a gold sphere (metallic, low roughness) for
//     screen-space reflections;
//   - a small emissive lamp sphere, emissive ~ 12 (far above 1, for bloom);
//   - a sun (directional, 3 lux) and a warm point light (20 cd);
//   - a thin-lens camera: f/2.8 focused at 5 m (focal length and sensor size left to the
//     depth-of-field node's defaults), aspect from the image.
// Meshes are world-space triangle lists with unit normals; all geometry lies within
// x in [-16, 16], y in [0, 6], z in [-26, 5].
#include "engine/scene/scene.h"

namespace ag::scene {

Scene demo_scene();

} // namespace ag::scene
