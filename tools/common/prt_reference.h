// The scenes, bakes and path-traced references shared by the PRT image tests: the CPU chain
// (tests/unit/prt_reference_test.cpp) and the GPU runtime on each backend
// (tests/conformance/prt_reference_tests.cpp) are compared with the same path-traced images.
#pragma once

#include "common/image.h"
#include "common/test_meshes.h"

#include <opal/opal_prt.h>

#include <cstdint>
#include <string>
#include <vector>

namespace opal::tools {

struct PrtScene {
    TestMesh mesh;
    std::vector<float> albedos;  // float[3] per vertex
};

// A unit sphere (icosphere, 2,562 vertices) whose albedo varies with the normal: convex.
PrtScene prt_convex_scene();
// A unit sphere resting just above a 5 x 5 ground plane: contact shadow and bounce light.
PrtScene prt_sphere_over_plane_scene();

// opal_prt_bake_diffuse of the scene, RGB, albedo factored out, on every hardware thread.
// Empty with *error on failure.
std::vector<float> prt_bake_rgb(const PrtScene& scene, opal_prt_bake_mode mode, uint32_t bounces, uint32_t rays,
                                uint32_t order, std::string* error);

// The path-traced image of the scene lit by the band-limited radiance of `light` (RGB SH of
// `order`), with `bounces` diffuse interreflections, seen through `view` and a GL-convention
// (clip z in [-w, w]) `projection`. Alpha 1 where a surface is seen, 0 elsewhere.
Image prt_path_traced(const PrtScene& scene, uint32_t bounces, uint32_t samples_per_pixel, const std::vector<float>& light,
                      uint32_t order, const float view[16], const float projection[16], uint32_t size,
                      std::string* error);

// RMSE over RGB of the pixels both images cover (alpha 1), relative to the reference's mean
// there; `pixels` receives how many pixels were compared.
double relative_rmse(const Image& actual, const Image& reference, uint64_t* pixels);

}  // namespace opal::tools
