// Triangle-mesh loaders for the tools (opal-bake, opal-demo): glTF 2.0 (.gltf with external or
// data: buffers, .glb, including KHR_draco_mesh_compression primitives), Draco (.drc) and
// Wavefront OBJ, into one flat indexed mesh ready for opal_prt_bake_diffuse.
//
// WHAT IS LOADED
//   glTF: every triangle primitive (modes TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN; points and
//   lines are skipped) of every mesh instanced by the nodes of the default scene (`scene`, else
//   scene 0; with no scenes, every root node; with no nodes, every mesh once untransformed),
//   with the node's world transform applied (matrix or TRS; normals by the inverse transpose,
//   winding flipped under a mirroring transform), all merged into one mesh. Attributes:
//   POSITION (required), NORMAL, COLOR_0 (vec3 or vec4, float or normalised integers; alpha
//   dropped) as per-vertex albedo. Material factors and textures are ignored. Required
//   extensions: KHR_draco_mesh_compression, KHR_mesh_quantization, and those touching only
//   materials, textures or lights; any other (EXT_meshopt_compression, ...) is an error.
//   Draco (.drc): a triangle mesh's POSITION, NORMAL and COLOR attributes.
//   OBJ: `v x y z [r g b]` (the optional colour is the albedo), `vn`, `f` with v, v/vt, v//vn
//   or v/vt/vn corners (1-based or negative, relative indices); polygons are fan-triangulated;
//   each distinct (position, normal) pair becomes one vertex. Other statements are ignored.
//
// NORMALS
//   A vertex without a usable normal (none in the file, or zero / non-finite) gets the
//   area-weighted mean of its triangles' face normals; one that belongs to no non-degenerate
//   triangle gets (0, 0, 1). Every output normal is unit length.
//
// ERRORS
//   Input is treated as hostile: every index, accessor and buffer view is bounds-checked, and
//   malformed or unsupported data (truncated files, out-of-range indices, non-finite positions,
//   sparse accessors, non-data/non-relative URIs, more than 2^31 vertices) makes the loader
//   return false with a message naming the file and the offending element; it never crashes.
//   On failure *mesh is left unchanged.
//
// THREADING: the functions share no state; different threads may load different files at once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace opal::tools {

struct Mesh {
    std::vector<float> positions;   // 3 floats per vertex
    std::vector<float> normals;     // 3 floats per vertex, unit length
    std::vector<float> albedos;     // 3 floats per vertex, linear RGB in [0, 1]; empty = none in the file
    std::vector<uint32_t> indices;  // 3 per triangle, each < vertex_count()

    // Where the data came from (for reports).
    uint32_t primitive_count = 0;        // glTF primitives merged (1 for .drc and .obj)
    uint32_t draco_primitive_count = 0;  // of which Draco-compressed (and 1 for .drc)
    uint32_t computed_normal_count = 0;  // vertices whose normal was computed (see NORMALS)

    uint32_t vertex_count() const { return uint32_t(positions.size() / 3); }
    uint32_t triangle_count() const { return uint32_t(indices.size() / 3); }
};

enum class MeshFormat { Gltf, Glb, Draco, Obj };

// The format for a file name's extension (.gltf, .glb, .drc, .obj, case-insensitive); false for
// any other name.
bool mesh_format_from_path(const std::string& path, MeshFormat* format);

// Loads the mesh in the file at `path`, its format chosen by the extension. A .gltf's relative
// buffer URIs are resolved against the file's folder. Returns false with *error on failure.
bool load_mesh(const std::string& path, Mesh* mesh, std::string* error);

// Loads a mesh from `size` bytes at `data` in `format`. `base_dir` resolves a .gltf's relative
// buffer URIs (empty: only data: URIs and the .glb BIN chunk are allowed). `name` prefixes the
// error messages. Returns false with *error on failure.
bool load_mesh_from_memory(const void* data, size_t size, MeshFormat format, const std::string& base_dir,
                           const std::string& name, Mesh* mesh, std::string* error);

// Writes `mesh` as an OBJ (v with the albedo when present, vn, f v//vn): what tools/data uses
// to convert meshes and what the tests use for fixtures. Returns false with *error on failure.
bool write_obj(const std::string& path, const Mesh& mesh, std::string* error);

}  // namespace opal::tools
