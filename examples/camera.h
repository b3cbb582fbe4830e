/* camera.h — the camera maths shared by the example hosts (GL and Vulkan): a right-handed
 * look-at view matrix, perspective projections for GL's [-1, 1] and Vulkan's [0, 1] clip depth,
 * and two matrix helpers. Matrices are column-major (element [column * 4 + row]), as
 * opal_frame_desc expects. Nothing here is Opal's API.
 * Header-only (static inline functions: an example that uses only some gets no warning). */
#ifndef OPAL_EXAMPLES_CAMERA_H
#define OPAL_EXAMPLES_CAMERA_H

#include <math.h>
#include <string.h>

/* Every example uses the same lens: vertical field of view 0.8 rad, near 0.1, far 50. */
#define CAMERA_FOV_Y 0.8f
#define CAMERA_NEAR 0.1f
#define CAMERA_FAR 50.0f

static inline void look_at(const float eye[3], const float target[3], const float up[3], float m[16])
{
    float f[3], s[3], u[3], length;
    int i;
    for (i = 0; i < 3; ++i)
        f[i] = target[i] - eye[i];
    length = sqrtf(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (i = 0; i < 3; ++i)
        f[i] /= length;
    s[0] = f[1] * up[2] - f[2] * up[1]; /* s = f x up: the camera's right */
    s[1] = f[2] * up[0] - f[0] * up[2];
    s[2] = f[0] * up[1] - f[1] * up[0];
    length = sqrtf(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    for (i = 0; i < 3; ++i)
        s[i] /= length;
    u[0] = s[1] * f[2] - s[2] * f[1]; /* u = s x f: the camera's up */
    u[1] = s[2] * f[0] - s[0] * f[2];
    u[2] = s[0] * f[1] - s[1] * f[0];
    memset(m, 0, 16 * sizeof(float));
    for (i = 0; i < 3; ++i) {
        m[i * 4 + 0] = s[i];
        m[i * 4 + 1] = u[i];
        m[i * 4 + 2] = -f[i]; /* the camera looks down -Z */
    }
    m[12] = -(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2]);
    m[13] = -(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2]);
    m[14] = f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2];
    m[15] = 1.0f;
}

/* GL's clip depth: near -> -1, far -> +1. */
static inline void perspective_gl(float fov_y, float aspect, float near_plane, float far_plane, float m[16])
{
    const float focal = 1.0f / tanf(fov_y * 0.5f);
    memset(m, 0, 16 * sizeof(float));
    m[0] = focal / aspect;
    m[5] = focal;
    m[10] = (far_plane + near_plane) / (near_plane - far_plane);
    m[11] = -1.0f;
    m[14] = 2.0f * far_plane * near_plane / (near_plane - far_plane);
}

/* Vulkan's clip depth: near -> 0, far -> 1. No Y flip: Opal keeps the picture the same on GL and
 * Vulkan, with texel row 0 at the bottom (NDC y = -1). */
static inline void perspective_zero_to_one(float fov_y, float aspect, float near_plane, float far_plane, float m[16])
{
    const float focal = 1.0f / tanf(fov_y * 0.5f);
    memset(m, 0, 16 * sizeof(float));
    m[0] = focal / aspect;
    m[5] = focal;
    m[10] = far_plane / (near_plane - far_plane);
    m[11] = -1.0f;
    m[14] = near_plane * far_plane / (near_plane - far_plane);
}

/* out = a * b */
static inline void multiply(const float a[16], const float b[16], float out[16])
{
    int c, r, k;
    for (c = 0; c < 4; ++c)
        for (r = 0; r < 4; ++r) {
            float sum = 0.0f;
            for (k = 0; k < 4; ++k)
                sum += a[k * 4 + r] * b[c * 4 + k];
            out[c * 4 + r] = sum;
        }
}

/* The point p (w = 1) transformed by the affine matrix m. */
static inline void transform_point(const float m[16], const float p[3], float out[3])
{
    int r;
    for (r = 0; r < 3; ++r)
        out[r] = m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r];
}

#endif /* OPAL_EXAMPLES_CAMERA_H */
