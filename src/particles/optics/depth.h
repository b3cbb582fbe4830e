// Hardware depth <-> view-space depth for perspective projections, with
// opal_frame_desc's conventions: GL [-1, 1] or Vulkan / D3D [0, 1] clip depth, reversed Z,
// infinite far plane, and stored values either as window depth ([0, 1]) or NDC z.
#pragma once

namespace opal::particles::optics {

struct DepthConvention {
    double near_plane = 0;   // > 0
    double far_plane = 0;    // > near_plane; unused with infinite_far
    bool zero_to_one = false;  // clip depth [0, 1]; else [-1, 1]
    bool reversed_z = false;
    bool infinite_far = false;
    bool ndc_values = false;   // stored values are NDC z; else window depth
};

// The range of stored values: [lowest, highest].
void stored_range(const DepthConvention& convention, double* lowest, double* highest);

// View depth (> 0, +infinity at the far end with infinite_far) of a stored value in range.
double linearize_depth(const DepthConvention& convention, double stored);

// The stored value of a view depth in [near, far] (+infinity allowed with infinite_far).
double encode_depth(const DepthConvention& convention, double view_depth);

}  // namespace opal::particles::optics
