// CPU references for the integration test scenes and the camera set-ups the foundation tests
// use on every backend.
#pragma once

#include "common/image.h"
#include "core/math.h"
#include "hosts/host.h"

#include <opal/opal.h>

#include <vector>

namespace opal::cts {

// A camera in one depth convention. `Standard` uses the backend's native clip range (GL
// [-1,1], Vulkan [0,1]); `Reversed` uses [0,1] with reversed Z on both; `ReversedInfinite`
// adds an infinite far plane.
struct Camera {
    core::Mat4 view;
    core::Mat4 projection;
    bool zero_to_one = false;
    bool reversed_z = false;
    bool infinite_far = false;
    float near_plane = 0.5f;
    float far_plane = 20.0f;
};

enum class DepthConvention { Standard, Reversed, ReversedInfinite };

// `mirrored` flips the projection's Y, as Vulkan hosts commonly do.
Camera make_camera(opal_backend_type backend, DepthConvention convention, uint32_t width, uint32_t height,
                   bool mirrored = false);

// An opal_frame_desc for `camera`, with `targets` (from Host::begin_frame) chained.
opal_frame_desc make_frame_desc(const Camera& camera, const void* targets);

// The window depth a view-space point at distance `distance` straight ahead gets.
double window_depth_at(const Camera& camera, double distance);

// Reference of OPAL_TEST_SCENE_LIT_MESH: colour (cleared to clear_color) and depth.
void reference_lit_mesh(const Camera& camera, uint32_t width, uint32_t height, const float clear_color[4],
                        const float base_color[4], const float light_direction[3], float ambient, tools::Image* color,
                        std::vector<float>* depth);

}  // namespace opal::cts
