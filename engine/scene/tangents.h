#pragma once
// Tangents for normal mapping where a glTF mesh has none, in the MikkTSpace convention
// (Morten Mikkelsen, "Simulation of Bump Mapping", MSc thesis, 2008; the convention
// Blender and the glTF sample models bake with, which glTF 2.0 names for generated
// tangents):
//   - each triangle's tangent is dp/du and its bitangent the image-up direction -dp/dv
//     (glTF's v runs down the image), from the corner positions and texture coordinates;
//   - a vertex's tangent is the sum over its corners of the triangle tangent projected onto
//     the plane normal to the vertex normal, normalised and weighted by the corner's angle;
//   - w = +1 where the triangle's bitangent lies along cross(normal, tangent), -1 where it
//     lies opposite (mirrored UVs); a vertex shared by triangles of both signs is split,
//     so a mirror seam gets two vertices;
//   - the shader rebuilds bitangent = w * cross(normal, tangent) per pixel (glTF 2.0 3.7.2.1).
// Triangles whose UVs have no area give no tangent; a vertex with none from any triangle
// gets an arbitrary unit vector normal to its normal (the normal map still bends it, but
// in no defined direction: such a mesh cannot be normal-mapped meaningfully).
// Vertices are not welded: what the file shares, shares a tangent (as mikktspace.c does
// for vertices equal in position, normal and UV).
#include "engine/scene/scene.h"

namespace ag::scene {

// Fills mesh.tangents from mesh.positions, mesh.normals and the texture coordinates of
// set `texcoord` (0: uvs, 1: uvs1), which must be present; may add vertices (see above).
void generate_tangents(Mesh& mesh, int texcoord);

} // namespace ag::scene
