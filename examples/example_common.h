/* example_common.h — what every example host shares, whatever its backend: the picture size and
 * program name (an example may define WIDTH, HEIGHT and EXAMPLE_NAME before including it), Opal's
 * error printer, an Opal context that logs warnings and errors to stderr, the frame's camera
 * (with camera.h's maths) and the PNG writer (stb). Included by osmesa_engine.h and vulkan_engine.h.
 * Header-only (static inline functions: an example that uses only some gets no warning). */
#ifndef OPAL_EXAMPLES_EXAMPLE_COMMON_H
#define OPAL_EXAMPLES_EXAMPLE_COMMON_H

#include <opal/opal.h>

#include "camera.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#ifndef WIDTH
#define WIDTH 320
#endif
#ifndef HEIGHT
#define HEIGHT 240
#endif
#ifndef EXAMPLE_NAME
#define EXAMPLE_NAME "example"
#endif

/* Prints Opal's message for a failed call; returns whether it succeeded. */
static inline int opal_ok(opal_result result, const char* call)
{
    if (result == OPAL_OK)
        return 1;
    fprintf(stderr, EXAMPLE_NAME ": %s failed: %s: %s\n", call, opal_result_string(result),
            opal_get_last_error_message());
    return 0;
}

static inline void log_message(uint32_t severity, uint32_t message_id, const char* message, void* user_data)
{
    static const char* const names[] = {"debug", "info", "warning", "error"};
    (void)message_id;
    (void)user_data;
    fprintf(stderr, "opal %s: %s\n", severity < 4 ? names[severity] : "message", message);
}

/* Opal's context, with warnings and errors logged to stderr. */
static inline int create_opal_context(opal_context* out)
{
    opal_context_desc context_desc;
    if (!opal_ok(opal_context_desc_defaults(&context_desc), "opal_context_desc_defaults"))
        return 0;
    context_desc.log_callback = log_message;
    context_desc.log_min_severity = OPAL_LOG_SEVERITY_WARNING;
    return opal_ok(opal_context_create(&context_desc, out), "opal_context_create");
}

/* The frame's camera, chained to the backend's `targets`: at `eye` looking at `target`, y up,
 * with camera.h's lens and the backend's clip depth range (GL [-1, 1], Vulkan [0, 1]). */
static inline int describe_camera(const float eye[3], const float target[3], opal_clip_depth clip_depth,
                                  void* targets, opal_frame_desc* frame)
{
    const float up[3] = {0.0f, 1.0f, 0.0f}, aspect = (float)WIDTH / (float)HEIGHT;
    if (!opal_ok(opal_frame_desc_defaults(frame), "opal_frame_desc_defaults"))
        return 0;
    frame->header.next = targets;
    look_at(eye, target, up, frame->view);
    if (clip_depth == OPAL_CLIP_DEPTH_ZERO_TO_ONE)
        perspective_zero_to_one(CAMERA_FOV_Y, aspect, CAMERA_NEAR, CAMERA_FAR, frame->projection);
    else
        perspective_gl(CAMERA_FOV_Y, aspect, CAMERA_NEAR, CAMERA_FAR, frame->projection);
    frame->near_plane = CAMERA_NEAR;
    frame->far_plane = CAMERA_FAR;
    frame->clip_depth = clip_depth;
    return 1;
}

#endif /* OPAL_EXAMPLES_EXAMPLE_COMMON_H */
