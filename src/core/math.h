// Small column-major matrix helpers shared by modules, tools and tests (GLM stays internal to
// the CPU cores that need more).
#pragma once

#include <cstdint>

namespace opal::core {

struct Mat4 {
    float m[16];  // column-major: m[col*4 + row]
};

Mat4 mat4_identity();
Mat4 mat4_from(const float values[16]);  // all zero -> identity (the C ABI's default)
Mat4 mat4_multiply(const Mat4& a, const Mat4& b);
bool mat4_invert(const Mat4& a, Mat4* out);
bool mat4_is_zero(const float values[16]);
bool all_finite(const float* values, uint32_t count);
// Right-handed perspective with vertical field of view `fovy_radians`, for the given clip depth
// range (zero_to_one) and optionally reversed Z or an infinite far plane.
Mat4 mat4_perspective(float fovy_radians, float aspect, float near_plane, float far_plane, bool zero_to_one,
                      bool reversed_z, bool infinite_far);
Mat4 mat4_look_at(const float eye[3], const float target[3], const float up[3]);
Mat4 mat4_translation(float x, float y, float z);
Mat4 mat4_scale(float x, float y, float z);
void mat4_transform_point(const Mat4& a, const float in[4], float out[4]);

}  // namespace opal::core
