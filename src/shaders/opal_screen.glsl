// Screen-space helpers shared by the modules that draw into the host's frame (src/screen/).
//
// Linear view depth from a host depth value: the window depth becomes NDC z
// (ndc_z = window * depth_to_ndc.x + depth_to_ndc.y: [0, 1] stays, [-1, 1] is 2 d - 1), the
// pixel centre becomes NDC xy through the viewport, and rows 2 and 3 of the inverse projection
// give the view-space z and w of the unprojected point (only those matter). Every clip range,
// reversed Z and infinite far work alike; a point behind the eye, at infinity or degenerate is
// "no geometry" (kOpalNoGeometry).
#ifndef OPAL_SCREEN_GLSL
#define OPAL_SCREEN_GLSL

const float kOpalNoGeometry = 3.0e38;

// The linear view depth (distance along -Z) of the host pixel whose centre is `pixel` (window
// coordinates) and whose stored depth is `window`.
float opal_linear_depth(float window, vec2 pixel, vec4 viewport, vec2 depth_to_ndc, vec4 inverse_row2,
                        vec4 inverse_row3) {
    vec2 ndc = 2.0 * (pixel - viewport.xy) / viewport.zw - 1.0;
    vec4 p = vec4(ndc, window * depth_to_ndc.x + depth_to_ndc.y, 1.0);
    float qz = dot(inverse_row2, p);
    float qw = dot(inverse_row3, p);
    if (abs(qw) < 1.0e-30) return kOpalNoGeometry;
    float depth = -qz / qw;
    return depth >= 0.0 ? min(depth, kOpalNoGeometry) : kOpalNoGeometry;
}

#endif
