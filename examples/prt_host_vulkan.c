/* prt_host_vulkan.c — the PrtLighting tutorial on Vulkan: bake, save, load and render
 * precomputed radiance transfer in a Vulkan engine with two frames in flight.
 *
 * The steps (the engine's device, frame slots and barriers come from vulkan_engine.h, shared
 * with the other Vulkan examples; steps 1 to 3, the loading and the lighting do not depend on
 * the backend and are in prt_scene.h, shared with prt_host_gl.c):
 *   1. the engine's mesh: a sphere resting on a floor;
 *   2. bake its per-vertex diffuse transfer on the CPU with shadows (opal_prt_bake_diffuse);
 *   3. store mesh + transfer in a PRT asset and save it as a .opalprt file;
 *   4. keep the mesh in the engine's own VkBuffer (interleaved position + normal, then the
 *      indices), read the file back and create a lighting object that draws that buffer in place
 *      (an opal_prt_host_geometry naming the VkBuffer: Opal uploads only the transfer and
 *      albedos);
 *   5. the frame loop, FRAMES frames with two in flight: per frame the engine waits for the frame
 *      two back (its slot's fence), sets the lighting, clears its targets in a pass of its own,
 *      lets Opal draw the lighting into them (opal_prt_lighting_render) and copies the picture
 *      out. The lighting alternates: odd frames a sky hemisphere plus a sun disc, even frames the
 *      sky alone (everything Opal records per frame must stay with its frame while the next
 *      one is recorded).
 * The checks, on every frame once its fence has signalled (exit status non-zero if one fails):
 *   - with the sun, the floor is darker in the sphere's contact shadow than 0.8 times the open
 *     floor (the transfer really carries visibility);
 *   - the sun lights the open floor: brighter there than under the sky alone;
 *   - every frame is bit-identical to the first frame with the same lighting.
 * It writes the first sun frame as an upright PNG to argv[1] (default prt_host_vulkan.png); the
 * .opalprt goes to argv[2] (default prt_host_vulkan.opalprt).
 *
 * Build: cc -std=c99 prt_host_vulkan.c -lopal -lvulkan -lm (see examples/CMakeLists.txt). */
#define EXAMPLE_NAME "prt_host_vulkan"
#include "vulkan_engine.h" /* the device, frames in flight, barriers, passes, cleanup */

#include "prt_scene.h" /* steps 1 to 3, load_lighting, the lighting and the shadow check */

#include <opal/opal_prt.h>

#define FRAMES 8
#define PICTURE_BYTES ((size_t)WIDTH * HEIGHT * 4) /* RGBA8 */

/* Step 4a: the engine's mesh in its own VkBuffer (prt_scene.h's interleave_mesh layout), usable
 * as a vertex and an index buffer, as Opal's host geometry requires. */
typedef struct EngineMesh {
    VkBuffer buffer;
    VkDeviceMemory memory;
    size_t size, index_offset;
} EngineMesh;

static int upload_engine_mesh(App* app, const Mesh* mesh, EngineMesh* out)
{
    void* data = NULL;
    unsigned char* bytes = interleave_mesh(mesh, &out->size, &out->index_offset);
    int ok = bytes != NULL &&
             create_host_buffer(app, out->size, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                                &out->buffer, &out->memory, &data);
    if (ok)
        memcpy(data, bytes, out->size); /* before the first submission that draws it */
    free(bytes);
    return ok;
}

/* What the checks collect over the frames. */
typedef struct Checks {
    unsigned char* first[2]; /* the first frame of each lighting (0: sky, 1: sky + sun) */
    double shadow, open[2];  /* the first sun frame's contact shadow; open floor per lighting */
    int shadowed;            /* every sun frame has the contact shadow */
    int identical;           /* every frame equals the first with its lighting */
    int checked;             /* frames checked */
} Checks;

static int has_sun(uint64_t frame_index)
{
    return (int)(frame_index & 1); /* odd frames */
}

/* Step 5a: one frame. */
static int record_frame(App* app, FrameSlot* slot, opal_prt_lighting lighting, opal_frame_desc* frame)
{
    const float background[4] = {0.05f, 0.06f, 0.08f, 1.0f};
    opal_vulkan_frame_targets targets;
    opal_prt_render_desc draw;

    /* The lighting is the CPU's: Opal rotates it into the object's frame at each render and
     * records it into this frame's command buffer. */
    if (!set_sky_and_sun(lighting, has_sun(app->frame_index)))
        return 0;

    /* The engine clears its own targets (Opal's draw only depth-tests against them). */
    begin_engine_pass(slot, background);
    vkCmdEndRendering(slot->commands);

    /* Opal's draw: the targets arrive in the layouts the engine's pass left and leave in what
     * the engine does next (the colour target is copied; the depth target could take more
     * depth-tested drawing). Opal's first barrier waits for the engine's pass. */
    if (!describe_frame(app, slot, prt_eye, prt_target, &targets, frame))
        return 0;
    targets.color.layout_before = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    targets.color.layout_after = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    targets.depth.layout_before = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    targets.depth.layout_after = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    if (!opal_ok(opal_prt_render_desc_defaults(&draw), "opal_prt_render_desc_defaults"))
        return 0;
    draw.exposure = 1.0f; /* a linear scale into the 8-bit target; tone mapping is the engine's */
    if (!opal_ok(opal_prt_lighting_render(lighting, frame, &draw), "opal_prt_lighting_render"))
        return 0;

    /* The engine's own work after Opal's: copy the picture out (Opal's last barrier made its
     * writes available to all later commands). */
    copy_to_readback(slot, 0);
    return 1;
}

/* Step 5b: the checks on a frame whose fence has signalled: its picture is in the slot's
 * read-back buffer. */
static int check_frame(const FrameSlot* slot, const opal_frame_desc* frame, Checks* checks)
{
    const unsigned char* pixels = (const unsigned char*)slot->readback_data;
    const int sun = has_sun(slot->frame_index);
    double shadow, open;
    const int shadowed = check_shadow(pixels, frame, &shadow, &open);
    if (!checks->first[sun]) {
        checks->first[sun] = (unsigned char*)malloc(PICTURE_BYTES);
        if (!checks->first[sun])
            return 0;
        memcpy(checks->first[sun], pixels, PICTURE_BYTES);
        checks->open[sun] = open;
        if (sun) {
            checks->shadow = shadow;
            checks->shadowed = 1;
        }
    } else if (memcmp(checks->first[sun], pixels, PICTURE_BYTES) != 0) {
        fprintf(stderr, EXAMPLE_NAME ": frame %u differs from the first frame with the same lighting\n",
                (unsigned)slot->frame_index);
        checks->identical = 0;
    }
    if (sun && !shadowed) {
        fprintf(stderr, EXAMPLE_NAME ": frame %u: no contact shadow (%.1f vs %.1f in the open)\n",
                (unsigned)slot->frame_index, shadow, open);
        checks->shadowed = 0;
    }
    ++checks->checked;
    return 1;
}

/* Step 5: the frame loop. The camera is the same every frame, so one frame desc (its matrices)
 * serves the checks of every frame. */
static int run_frames(App* app, opal_prt_lighting lighting, Checks* checks)
{
    opal_frame_desc frame;
    int i;
    memset(&frame, 0, sizeof(frame));
    for (i = 0; i < FRAMES; ++i) {
        /* Waits for the frame two back; its picture is still in the slot: check it first. */
        FrameSlot* slot = begin_frame(app);
        if (!slot || (slot->frame_index && !check_frame(slot, &frame, checks)))
            return 0;
        if (!record_frame(app, slot, lighting, &frame) || !submit_frame(app, slot))
            return 0;
    }
    /* The last frames in flight, oldest first. */
    if (!finish_frames(app))
        return 0;
    for (i = FRAMES_IN_FLIGHT - 1; i >= 0; --i)
        if (!check_frame(slot_of(app, app->frame_index - (uint64_t)i), &frame, checks))
            return 0;
    return 1;
}

static int report(const Checks* checks)
{
    int passed = checks->checked == FRAMES;
    printf("frames checked: %d of %d, two in flight (odd frames sky + sun, even frames sky)\n", checks->checked,
           FRAMES);
    if (!checks->first[0] || !checks->first[1]) {
        fprintf(stderr, EXAMPLE_NAME ": a check FAILED: no frame was drawn with %s\n",
                checks->first[1] ? "the sky alone" : "the sun");
        return 0;
    }
    printf("floor brightness with the sun: %.1f in the contact shadow, %.1f in the open (%s)\n", checks->shadow,
           checks->open[1], checks->shadowed ? "shadowed, as baked, in every sun frame" : "NOT shadowed");
    passed &= checks->shadowed;
    printf("open floor: %.1f with the sun, %.1f under the sky alone (expected brighter with the sun)\n",
           checks->open[1], checks->open[0]);
    passed &= checks->open[1] > checks->open[0] + 10.0;
    printf("every frame bit-identical to the first with its lighting: %s\n", checks->identical ? "yes" : "NO");
    passed &= checks->identical;
    if (!passed)
        fprintf(stderr, EXAMPLE_NAME ": a check FAILED\n");
    return passed;
}

int main(int argc, char** argv)
{
    const char* png = argc > 1 ? argv[1] : "prt_host_vulkan.png";
    const char* asset_path = argc > 2 ? argv[2] : "prt_host_vulkan.opalprt";
    App app;
    Mesh mesh;
    EngineMesh engine_mesh;
    Checks checks;
    opal_prt_lighting lighting = NULL;
    int ok, passed = 0;
    memset(&app, 0, sizeof(app));
    memset(&mesh, 0, sizeof(mesh));
    memset(&engine_mesh, 0, sizeof(engine_mesh));
    memset(&checks, 0, sizeof(checks));
    checks.identical = 1;
    ok = create_device(&app) && create_frames(&app, VK_FORMAT_R8G8B8A8_UNORM, PICTURE_BYTES) && make_mesh(&mesh);
    ok = ok && create_opal_vulkan(&app);
    ok = ok && bake_and_save(app.context, &mesh, asset_path);
    ok = ok && upload_engine_mesh(&app, &mesh, &engine_mesh);
    ok = ok && load_lighting(app.context, app.backend, asset_path, (uint64_t)engine_mesh.buffer, engine_mesh.size,
                             engine_mesh.index_offset, &lighting);
    ok = ok && run_frames(&app, lighting, &checks);
    if (ok) { /* the picture is written even when a check fails: it shows what went wrong */
        passed = report(&checks);
        ok = checks.first[1] && write_png(checks.first[1], png) && passed;
    }
    /* The GPU must be done with every frame that drew the lighting before it goes (cleanup waits
     * too, but the lighting must go before its backend). */
    if (app.device)
        vkDeviceWaitIdle(app.device);
    if (lighting)
        opal_prt_lighting_destroy(lighting); /* before its backend, and before the engine's buffer */
    if (engine_mesh.buffer) {
        vkDestroyBuffer(app.device, engine_mesh.buffer, NULL);
        vkFreeMemory(app.device, engine_mesh.memory, NULL);
    }
    free_mesh(&mesh);
    free(checks.first[0]);
    free(checks.first[1]);
    if (!cleanup(&app))
        ok = 0;
    return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
