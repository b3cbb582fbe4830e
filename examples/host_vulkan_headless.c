/* host_vulkan_headless.c — the Vulkan integration tutorial: a minimal "engine" that owns its
 * Vulkan 1.3 device and render targets and lets Opal draw into one frame.
 *
 * What an engine has to do, in order (steps 1 and 2, the engine's own Vulkan work, are in
 * vulkan_engine.h, shared with the other Vulkan examples; the Opal steps are below):
 *   1. create a Vulkan 1.3 device with what opal_vulkan.h requires: the dynamicRendering
 *      feature, VK_KHR_push_descriptor, and a queue that does graphics and compute (no other
 *      feature: Opal's shaders are SPIR-V 1.5 and need no maintenance4);
 *   2. create its render targets: a colour image and a depth image (the depth image also
 *      SAMPLED, since Opal's modules read the host's depth), and a command buffer and fence;
 *   3. create an Opal context and a Vulkan backend on that device (create_opal_vulkan in
 *      vulkan_engine.h), telling Opal how many frames the engine keeps in flight: one here,
 *      as this engine waits for its frame;
 *   4. each frame: begin its command buffer, describe the targets in an
 *      opal_vulkan_frame_targets (images, views, formats, the layouts they are in and the layouts
 *      Opal must leave them in, the frame counter), chain it into an opal_frame_desc with the
 *      camera, and call Opal's render functions (here the built-in test scene); then record its
 *      own work, submit, wait;
 *   5. destroy the backend after the GPU is done, then the context, then its own objects.
 * prt_host_vulkan.c and particles_host_vulkan.c run a frame loop with two frames in flight.
 *
 * This program renders OPAL_TEST_SCENE_LIT_MESH at 320x240 on the first Vulkan 1.3 device
 * (lavapipe works), reads the colour target back and writes a PNG to argv[1] (default
 * host_vulkan_headless.png). It exits non-zero on any failure and prints Opal's message.
 *
 * Build: cc -std=c99 host_vulkan_headless.c -lopal -lvulkan -lm (see examples/CMakeLists.txt). */
#define EXAMPLE_NAME "host_vulkan_headless"
#define FRAMES_IN_FLIGHT 1
#include "vulkan_engine.h" /* steps 1 and 2 and the engine's helpers: device, targets, frames */

/* Step 4: one frame. */
static int render_frame(App* app)
{
    const float eye[3] = {2.6f, 2.0f, 3.4f}, target[3] = {0.0f, 0.3f, 0.0f};
    opal_vulkan_frame_targets targets;
    opal_frame_desc frame;
    opal_test_scene_desc scene;
    FrameSlot* slot = begin_frame(app); /* frame 1: nothing to wait for yet */
    if (!slot || !describe_frame(app, slot, eye, target, &targets, &frame))
        return 0;

    /* The layouts. Fresh images are UNDEFINED (the scene clears them); afterwards the engine
     * wants to copy the colour target, so Opal leaves it in TRANSFER_SRC_OPTIMAL, and the depth
     * target ready for more depth-tested drawing. */
    targets.color.layout_before = VK_IMAGE_LAYOUT_UNDEFINED;
    targets.color.layout_after = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    targets.depth.layout_before = VK_IMAGE_LAYOUT_UNDEFINED;
    targets.depth.layout_after = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;

    /* The built-in integration check: if this looks right, Opal sees the targets and camera. */
    if (!opal_ok(opal_test_scene_desc_defaults(&scene), "opal_test_scene_desc_defaults"))
        return 0;
    scene.scene = OPAL_TEST_SCENE_LIT_MESH;
    scene.clear = 1;
    scene.clear_color[0] = 0.1f;
    scene.clear_color[1] = 0.12f;
    scene.clear_color[2] = 0.16f;
    scene.clear_color[3] = 1.0f;
    if (!opal_ok(opal_test_scene_render(app->backend, &frame, &scene), "opal_test_scene_render"))
        return 0;

    /* The engine's own work after Opal's, in the same command buffer: copy the colour target
     * (already in TRANSFER_SRC_OPTIMAL, with Opal's barrier to all later commands). */
    copy_to_readback(slot, 0);
    return submit_frame(app, slot) && finish_frames(app);
}

static int check_and_write(App* app, const char* path)
{
    const unsigned char* pixels = (const unsigned char*)app->frames[0].readback_data;
    /* The sphere fills the middle of the picture: a background-coloured centre means nothing
     * was drawn (26/255 is the clear colour's red). */
    const unsigned char* centre = pixels + ((HEIGHT / 2) * WIDTH + WIDTH / 2) * 4;
    if (centre[0] == 26 && centre[1] == 31 && centre[2] == 41) {
        fprintf(stderr, EXAMPLE_NAME ": the centre pixel is the clear colour; the scene did not render\n");
        return 0;
    }
    return write_png(pixels, path);
}

int main(int argc, char** argv)
{
    const char* path = argc > 1 ? argv[1] : "host_vulkan_headless.png";
    App app;
    int ok;
    memset(&app, 0, sizeof(app));
    ok = create_device(&app) && create_frames(&app, VK_FORMAT_R8G8B8A8_UNORM, (VkDeviceSize)WIDTH * HEIGHT * 4) &&
         create_opal_vulkan(&app) && render_frame(&app) && check_and_write(&app, path);
    /* Step 5, cleanup() in vulkan_engine.h: Opal first, after the GPU is done, then the engine. */
    if (!cleanup(&app))
        ok = 0;
    return ok ? 0 : 1;
}
