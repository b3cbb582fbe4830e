#include "core/math.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace opal::core;

namespace {

float ndc_depth(const Mat4& projection, float distance) {
    const float point[4] = {0, 0, -distance, 1};
    float clip[4];
    mat4_transform_point(projection, point, clip);
    return clip[2] / clip[3];
}

}  // namespace

TEST(Math, PerspectiveMapsPlanesToTheDepthRangeEnds) {
    struct Case { bool zero_to_one, reversed; float at_near, at_far; };
    const Case cases[] = {{false, false, -1, 1}, {true, false, 0, 1}, {true, true, 1, 0}, {false, true, 1, -1}};
    for (const Case& c : cases) {
        const Mat4 p = mat4_perspective(1.0f, 1.5f, 0.5f, 50.0f, c.zero_to_one, c.reversed, false);
        EXPECT_NEAR(ndc_depth(p, 0.5f), c.at_near, 1e-5) << c.zero_to_one << c.reversed;
        EXPECT_NEAR(ndc_depth(p, 50.0f), c.at_far, 1e-5) << c.zero_to_one << c.reversed;
    }
}

TEST(Math, InfiniteFarApproachesTheFarEnd) {
    const Mat4 p = mat4_perspective(1.0f, 1.0f, 0.1f, 0.0f, true, true, true);
    EXPECT_NEAR(ndc_depth(p, 0.1f), 1.0f, 1e-6);
    EXPECT_NEAR(ndc_depth(p, 1e6f), 0.0f, 1e-6);
    EXPECT_NEAR(ndc_depth(p, 0.2f), 0.5f, 1e-6);  // reversed infinite: depth = near / distance
}

TEST(Math, InverseTimesMatrixIsIdentity) {
    const float eye[3] = {1, 2, 3}, target[3] = {0, 0.5f, 0}, up[3] = {0, 1, 0};
    const Mat4 m = mat4_multiply(mat4_perspective(0.9f, 1.3f, 0.3f, 30.0f, false, false, false), mat4_look_at(eye, target, up));
    Mat4 inverse;
    ASSERT_TRUE(mat4_invert(m, &inverse));
    const Mat4 product = mat4_multiply(inverse, m);
    for (int i = 0; i < 16; ++i) EXPECT_NEAR(product.m[i], (i % 5 == 0) ? 1.0f : 0.0f, 1e-5) << i;
    Mat4 zero{};
    EXPECT_FALSE(mat4_invert(zero, &inverse));
}

TEST(Math, LookAtPutsTheEyeAtTheOriginLookingDownMinusZ) {
    const float eye[3] = {3, 1, 2}, target[3] = {0, 1, 2}, up[3] = {0, 1, 0};
    const Mat4 view = mat4_look_at(eye, target, up);
    const float e[4] = {3, 1, 2, 1}, t[4] = {0, 1, 2, 1};
    float out[4];
    mat4_transform_point(view, e, out);
    EXPECT_NEAR(out[0], 0, 1e-6);
    EXPECT_NEAR(out[1], 0, 1e-6);
    EXPECT_NEAR(out[2], 0, 1e-6);
    mat4_transform_point(view, t, out);
    EXPECT_NEAR(out[2], -3, 1e-6);
}

TEST(Math, ZeroMatrixMeansIdentity) {
    const float zero[16] = {};
    const Mat4 m = mat4_from(zero);
    for (int i = 0; i < 16; ++i) EXPECT_EQ(m.m[i], (i % 5 == 0) ? 1.0f : 0.0f);
    const float values[3] = {1, NAN, 2};
    EXPECT_FALSE(all_finite(values, 3));
    EXPECT_TRUE(all_finite(values, 1));
}
