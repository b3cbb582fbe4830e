#include "math.h"

#include <cmath>

namespace opal::core {

Mat4 mat4_identity() {
    Mat4 r{};
    r.m[0] = r.m[5] = r.m[10] = r.m[15] = 1.0f;
    return r;
}

bool mat4_is_zero(const float values[16]) {
    for (int i = 0; i < 16; ++i)
        if (values[i] != 0.0f) return false;
    return true;
}

Mat4 mat4_from(const float values[16]) {
    if (mat4_is_zero(values)) return mat4_identity();
    Mat4 r;
    for (int i = 0; i < 16; ++i) r.m[i] = values[i];
    return r;
}

bool all_finite(const float* values, uint32_t count) {
    for (uint32_t i = 0; i < count; ++i)
        if (!std::isfinite(values[i])) return false;
    return true;
}

Mat4 mat4_multiply(const Mat4& a, const Mat4& b) {
    Mat4 r{};
    for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) {
            double sum = 0;
            for (int k = 0; k < 4; ++k) sum += double(a.m[k * 4 + row]) * double(b.m[col * 4 + k]);
            r.m[col * 4 + row] = float(sum);
        }
    return r;
}

bool mat4_invert(const Mat4& a, Mat4* out) {
    // Gauss-Jordan with partial pivoting in double precision.
    double work[4][8];
    for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 4; ++col) {
            work[row][col] = a.m[col * 4 + row];
            work[row][col + 4] = row == col ? 1.0 : 0.0;
        }
    for (int col = 0; col < 4; ++col) {
        int pivot = col;
        for (int row = col + 1; row < 4; ++row)
            if (std::fabs(work[row][col]) > std::fabs(work[pivot][col])) pivot = row;
        if (std::fabs(work[pivot][col]) < 1e-30) return false;
        if (pivot != col)
            for (int k = 0; k < 8; ++k) std::swap(work[pivot][k], work[col][k]);
        double inv = 1.0 / work[col][col];
        for (int k = 0; k < 8; ++k) work[col][k] *= inv;
        for (int row = 0; row < 4; ++row) {
            if (row == col) continue;
            double factor = work[row][col];
            for (int k = 0; k < 8; ++k) work[row][k] -= factor * work[col][k];
        }
    }
    for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 4; ++col) out->m[col * 4 + row] = float(work[row][col + 4]);
    return true;
}

Mat4 mat4_perspective(float fovy_radians, float aspect, float n, float f, bool zero_to_one, bool reversed_z,
                      bool infinite_far) {
    Mat4 r{};
    const float t = 1.0f / std::tan(fovy_radians * 0.5f);
    r.m[0] = t / aspect;
    r.m[5] = t;
    r.m[11] = -1.0f;
    // Depth row: clip.z = A * z_view + B, clip.w = -z_view; ndc = A*... mapping near/far to the
    // range ends (swapped for reversed Z).
    double d_near = reversed_z ? 1.0 : (zero_to_one ? 0.0 : -1.0);
    double d_far = reversed_z ? (zero_to_one ? 0.0 : -1.0) : 1.0;
    double A, B;
    if (infinite_far) {
        // ndc(z) = -A - B/z; z -> -inf gives -A = d_far; z = -n gives -A + B/n = d_near.
        A = -d_far;
        B = (d_near - d_far) * n;
    } else {
        // ndc(z) = (A z + B) / (-z): at z=-n: (-A n + B)/n = d_near, at z=-f: (-A f + B)/f = d_far.
        A = (d_far * f - d_near * n) / (n - f);
        B = n * (d_near + A);
    }
    r.m[10] = float(A);
    r.m[14] = float(B);
    return r;
}

Mat4 mat4_look_at(const float eye[3], const float target[3], const float up[3]) {
    double f[3] = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]};
    double fl = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (double& v : f) v /= fl;
    double s[3] = {f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]};
    double sl = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    for (double& v : s) v /= sl;
    double u[3] = {s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2], s[0] * f[1] - s[1] * f[0]};
    Mat4 r = mat4_identity();
    for (int i = 0; i < 3; ++i) {
        r.m[i * 4 + 0] = float(s[i]);
        r.m[i * 4 + 1] = float(u[i]);
        r.m[i * 4 + 2] = float(-f[i]);
    }
    r.m[12] = float(-(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2]));
    r.m[13] = float(-(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2]));
    r.m[14] = float(f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2]);
    return r;
}

Mat4 mat4_translation(float x, float y, float z) {
    Mat4 r = mat4_identity();
    r.m[12] = x;
    r.m[13] = y;
    r.m[14] = z;
    return r;
}

Mat4 mat4_scale(float x, float y, float z) {
    Mat4 r = mat4_identity();
    r.m[0] = x;
    r.m[5] = y;
    r.m[10] = z;
    return r;
}

void mat4_transform_point(const Mat4& a, const float in[4], float out[4]) {
    for (int row = 0; row < 4; ++row) {
        double sum = 0;
        for (int k = 0; k < 4; ++k) sum += double(a.m[k * 4 + row]) * in[k];
        out[row] = float(sum);
    }
}

}  // namespace opal::core
