/* particles_host_vulkan.c — the ParticleFX tutorial on Vulkan: an explosion of dust, fire and
 * smoke drawn as spherical billboards into a Vulkan engine's own HDR colour and depth targets,
 * with two frames in flight.
 *
 * The steps (the device, frame slots, barriers and passes come from vulkan_engine.h, shared with
 * the other Vulkan examples; the scene's geometry, the camera's flight, the explosion's setup
 * and draws and the checks do not depend on the backend and are in explosion_scene.h, shared
 * with particles_host_gl.c):
 *   1. the engine's scene: a ground plane and an opaque box that stands inside the explosion,
 *      drawn by the engine's own pipeline (shaders/explosion_scene.vert and .frag) into its own
 *      R16G16B16A16_SFLOAT colour + D32_SFLOAT depth images, one pair per frame in flight;
 *   2. the explosion preset (opal_particle_explosion_create): three particle systems, dust,
 *      fire and smoke, stepped on the CPU with a fixed time step (opal_particle_system_step);
 *   3. one particle renderer on the Vulkan backend (opal_particle_renderer_create) with an HDR
 *      black-body table (relative luminance: cooling fire dims as a black body does);
 *   4. per frame, into the frame's command buffer: the engine draws its scene and copies it out
 *      (the particle-free picture the checks compare with), then the three layers are drawn in
 *      the order dust, fire, smoke (one opal_particle_renderer_render each, smoke last) with
 *      SPHERICAL billboards, which read the engine's depth image so the box and the ground cut
 *      the particles softly, and the engine copies the finished frame out. The three Opal calls
 *      share one opal_vulkan_frame_targets: each call's layout_before is the layout the previous
 *      one left (its layout_after), and all pass the same frame_index.
 * Two frames are in flight: frame F is recorded while the GPU may still execute frame F - 1, and
 * its slot (command buffer, fence, targets, read-back buffer) is reused only after frame F - 2's
 * fence has signalled. So a frame is checked when its slot comes round again (or at the end),
 * with what the simulation looked like when it was recorded (FrameFacts).
 * The checks, known answers on every frame (exit status non-zero when one fails):
 *   - no pixel is NaN or infinite;
 *   - the early fireball has bright, warm pixels (R > G > B, R > 1 in linear HDR), and while
 *     the fire is hot its brightest pixel is 0.4 to 1 times what the hottest particle emits
 *     (opal_particle_blackbody_color of the renderer's table times the emission scale);
 *   - the particles cover part of the box (its pixels differ from the particle-free picture);
 *   - ground pixels within 3 m of the box that no particle's billboard quad covers are
 *     bit-identical to the particle-free picture (the renderer touches nothing outside its quads);
 *   - with the eye deep inside a smoke particle, the view is hazed almost everywhere (the
 *     near plane cuts no hole into the billboard);
 *   - every one of the FRAMES frames was checked.
 * It writes a 2 x 2 contact sheet of four frames, tone mapped, as a PNG to argv[1] (default
 * particles_host_vulkan.png); argv[2..5] optionally choose the four frames (0..104).
 *
 * Build: glslangValidator -V --target-env vulkan1.2 --vn explosion_scene_vert -o
 * explosion_scene_vert.h shaders/explosion_scene.vert (and the same for .frag), then
 * cc -std=c99 particles_host_vulkan.c -lopal -lvulkan -lm (see examples/CMakeLists.txt). */
#define EXAMPLE_NAME "particles_host_vulkan"
#include "vulkan_engine.h" /* the device, frames in flight, barriers, passes, cleanup */

#include "explosion_scene.h" /* the scene, the flight, the explosion and the checks */

#include <opal/opal_particles.h>

#include "explosion_scene_frag.h" /* SPIR-V, compiled from shaders/ at build time */
#include "explosion_scene_vert.h"

#define COLOR_FORMAT VK_FORMAT_R16G16B16A16_SFLOAT /* fire needs values above 1 */
#define PICTURE_BYTES ((size_t)WIDTH * HEIGHT * 8)  /* RGBA16F */
/* Each frame copies two pictures into its read-back buffer: the scene, then the final frame. */
#define BASE_OFFSET 0
#define FINAL_OFFSET PICTURE_BYTES

/* ---- step 1: the engine's own scene ----------------------------------------------------- */

typedef struct Scene {
    VkBuffer vertices;
    VkDeviceMemory memory;
    VkPipelineLayout layout;
    VkPipeline pipeline;
} Scene;

/* The shaders' push constants (std430 layout: vec3s padded to vec4). */
typedef struct ScenePush {
    float view_projection[16];
    float sun_direction[4], sun_irradiance[4], sky_radiance[4];
} ScenePush;

static int create_shader(App* app, const uint32_t* code, size_t size, VkShaderModule* out)
{
    VkShaderModuleCreateInfo info = {.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = size;
    info.pCode = code;
    return vk_ok(vkCreateShaderModule(app->device, &info, NULL, out), "vkCreateShaderModule");
}

/* The scene's vertex buffer and a pipeline for dynamic rendering into the engine's formats:
 * depth-tested (LESS) and depth-writing, back faces culled. Vulkan's facing rule measures a
 * triangle's area with the opposite sign to GL's (its framebuffer y is taken to point down), so
 * with GL's projection and no Y flip, as Opal keeps it, the scene's counter-clockwise triangles
 * are the VK_FRONT_FACE_CLOCKWISE ones. */
static int make_scene(App* app, Scene* s)
{
    static const VkVertexInputAttributeDescription attributes[4] = {
        {0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},  /* position */
        {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 12}, /* normal */
        {2, 0, VK_FORMAT_R32G32B32_SFLOAT, 24}, /* albedo */
        {3, 0, VK_FORMAT_R32_SFLOAT, 36}};      /* material id */
    const VkVertexInputBindingDescription binding = {0, VERTEX_FLOATS * sizeof(float), VK_VERTEX_INPUT_RATE_VERTEX};
    const VkFormat color_format = COLOR_FORMAT;
    const VkPushConstantRange push_range = {VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                                            sizeof(ScenePush)};
    const VkViewport viewport = {0.0f, 0.0f, (float)WIDTH, (float)HEIGHT, 0.0f, 1.0f};
    const VkRect2D scissor = {{0, 0}, {WIDTH, HEIGHT}};
    VkShaderModule modules[2] = {VK_NULL_HANDLE, VK_NULL_HANDLE};
    VkPipelineShaderStageCreateInfo stages[2];
    VkPipelineVertexInputStateCreateInfo vertex_input = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    VkPipelineInputAssemblyStateCreateInfo assembly = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    VkPipelineViewportStateCreateInfo viewport_state = {.sType = VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    VkPipelineRasterizationStateCreateInfo raster = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    VkPipelineMultisampleStateCreateInfo multisample = {
        .sType = VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    VkPipelineDepthStencilStateCreateInfo depth = {.sType = VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    VkPipelineColorBlendAttachmentState blend_attachment;
    VkPipelineColorBlendStateCreateInfo blend = {.sType = VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    VkPipelineRenderingCreateInfo rendering = {.sType = VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    VkPipelineLayoutCreateInfo layout_info = {.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    VkGraphicsPipelineCreateInfo info = {.sType = VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    void* data = NULL;
    int i, ok;

    /* The vertices (explosion_scene.h), written once before the first frame is submitted. */
    if (!create_host_buffer(app, SCENE_VERTICES * VERTEX_FLOATS * sizeof(float), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT,
                            &s->vertices, &s->memory, &data))
        return 0;
    scene_vertices((float*)data);

    layout_info.pushConstantRangeCount = 1;
    layout_info.pPushConstantRanges = &push_range;
    ok = vk_ok(vkCreatePipelineLayout(app->device, &layout_info, NULL, &s->layout), "vkCreatePipelineLayout") &&
         create_shader(app, explosion_scene_vert, sizeof(explosion_scene_vert), &modules[0]) &&
         create_shader(app, explosion_scene_frag, sizeof(explosion_scene_frag), &modules[1]);
    if (ok) {
        memset(stages, 0, sizeof(stages));
        for (i = 0; i < 2; ++i) {
            stages[i].sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
            stages[i].stage = i == 0 ? VK_SHADER_STAGE_VERTEX_BIT : VK_SHADER_STAGE_FRAGMENT_BIT;
            stages[i].module = modules[i];
            stages[i].pName = "main";
        }
        vertex_input.vertexBindingDescriptionCount = 1;
        vertex_input.pVertexBindingDescriptions = &binding;
        vertex_input.vertexAttributeDescriptionCount = 4;
        vertex_input.pVertexAttributeDescriptions = attributes;
        assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
        viewport_state.viewportCount = 1;
        viewport_state.pViewports = &viewport;
        viewport_state.scissorCount = 1;
        viewport_state.pScissors = &scissor;
        raster.polygonMode = VK_POLYGON_MODE_FILL;
        raster.cullMode = VK_CULL_MODE_BACK_BIT;
        raster.frontFace = VK_FRONT_FACE_CLOCKWISE;
        raster.lineWidth = 1.0f;
        multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
        depth.depthTestEnable = VK_TRUE;
        depth.depthWriteEnable = VK_TRUE;
        depth.depthCompareOp = VK_COMPARE_OP_LESS;
        memset(&blend_attachment, 0, sizeof(blend_attachment));
        blend_attachment.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT |
                                          VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
        blend.attachmentCount = 1;
        blend.pAttachments = &blend_attachment;
        rendering.colorAttachmentCount = 1;
        rendering.pColorAttachmentFormats = &color_format;
        rendering.depthAttachmentFormat = DEPTH_FORMAT;
        info.pNext = &rendering; /* dynamic rendering: no VkRenderPass */
        info.stageCount = 2;
        info.pStages = stages;
        info.pVertexInputState = &vertex_input;
        info.pInputAssemblyState = &assembly;
        info.pViewportState = &viewport_state;
        info.pRasterizationState = &raster;
        info.pMultisampleState = &multisample;
        info.pDepthStencilState = &depth;
        info.pColorBlendState = &blend;
        info.layout = s->layout;
        ok = vk_ok(vkCreateGraphicsPipelines(app->device, VK_NULL_HANDLE, 1, &info, NULL, &s->pipeline),
                   "vkCreateGraphicsPipelines");
    }
    for (i = 0; i < 2; ++i)
        vkDestroyShaderModule(app->device, modules[i], NULL);
    return ok;
}

/* The engine's part of a frame: clear (sky, alpha 0 = "no surface"), ground and box, then the
 * particle-free picture copied out for the checks. Leaves the colour image in
 * TRANSFER_SRC_OPTIMAL and the depth image in DEPTH_ATTACHMENT_OPTIMAL. */
static void draw_scene(const Scene* s, FrameSlot* slot, const opal_frame_desc* frame)
{
    const float sky[4] = {sky_radiance[0], sky_radiance[1], sky_radiance[2], 0.0f};
    const VkDeviceSize offset = 0;
    ScenePush push;
    memset(&push, 0, sizeof(push));
    multiply(frame->projection, frame->view, push.view_projection);
    memcpy(push.sun_direction, sun_direction, sizeof(sun_direction));
    memcpy(push.sun_irradiance, sun_irradiance, sizeof(sun_irradiance));
    memcpy(push.sky_radiance, sky_radiance, sizeof(sky_radiance));

    begin_engine_pass(slot, sky);
    vkCmdBindPipeline(slot->commands, VK_PIPELINE_BIND_POINT_GRAPHICS, s->pipeline);
    vkCmdPushConstants(slot->commands, s->layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                       sizeof(push), &push);
    vkCmdBindVertexBuffers(slot->commands, 0, 1, &s->vertices, &offset);
    vkCmdDraw(slot->commands, SCENE_VERTICES, 1, 0, 0);
    vkCmdEndRendering(slot->commands);

    image_barrier(slot->commands, slot->color.image, VK_IMAGE_ASPECT_COLOR_BIT,
                  VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                  VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                  VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    copy_to_readback(slot, BASE_OFFSET);
}

static void destroy_scene(App* app, Scene* s)
{
    if (!app->device)
        return;
    vkDestroyPipeline(app->device, s->pipeline, NULL);
    vkDestroyPipelineLayout(app->device, s->layout, NULL);
    vkDestroyBuffer(app->device, s->vertices, NULL);
    vkFreeMemory(app->device, s->memory, NULL);
}

/* ---- step 4: one frame --------------------------------------------------------------------- */

/* Records frame app->frame_index into its slot: the scene, then the three layers into the same
 * command buffer. */
static int record_frame(App* app, FrameSlot* slot, const Scene* scene, opal_particle_renderer renderer,
                        opal_particle_system* systems, const float eye[3], const float target[3],
                        opal_frame_desc* frame, uint32_t* drawn)
{
    opal_vulkan_frame_targets targets;
    int layer;
    if (!describe_frame(app, slot, eye, target, &targets, frame))
        return 0;
    draw_scene(scene, slot, frame);

    /* The layouts the engine's commands left. */
    targets.color.layout_before = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    targets.depth.layout_before = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    /* dust, fire, smoke: each layer composited over what is there, smoke last */
    for (layer = 0; layer < OPAL_PARTICLE_EXPLOSION_LAYER_COUNT; ++layer) {
        const int last = layer == OPAL_PARTICLE_EXPLOSION_LAYER_COUNT - 1;
        /* Between the layers the colour image stays an attachment; after the last, the engine
         * copies it. The particles only read the depth image. */
        targets.color.layout_after =
            last ? VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL : VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        targets.depth.layout_after = VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL;
        if (!draw_layer(renderer, frame, systems[layer], layer, drawn))
            return 0;
        /* The next call finds the images where this one left them. */
        targets.color.layout_before = targets.color.layout_after;
        targets.depth.layout_before = targets.depth.layout_after;
    }
    copy_to_readback(slot, FINAL_OFFSET); /* Opal's last barrier made its writes available */
    return 1;
}

/* ---- the checks on a completed frame ------------------------------------------------------- */

/* IEEE 754 binary16 to float (infinities and NaN kept: a check looks for them). */
static float half_to_float(uint16_t h)
{
    const uint32_t sign = (uint32_t)(h >> 15) << 31, exponent = (h >> 10) & 0x1fu, mantissa = h & 0x3ffu;
    uint32_t bits;
    float f;
    if (exponent == 0) { /* zero or subnormal: mantissa * 2^-24 */
        f = ldexpf((float)mantissa, -24);
        return sign ? -f : f;
    }
    if (exponent == 0x1f)
        bits = sign | 0x7f800000u | (mantissa << 13);
    else
        bits = sign | ((exponent + 112u) << 23) | (mantissa << 13);
    memcpy(&f, &bits, sizeof(f));
    return f;
}

static void to_float(const void* halves, float* rgba)
{
    const uint16_t* h = (const uint16_t*)halves;
    size_t i;
    for (i = 0; i < (size_t)WIDTH * HEIGHT * 4; ++i)
        rgba[i] = half_to_float(h[i]);
}

/* Measures the frame last recorded into `slot`, whose fence has signalled: both its pictures are
 * in the read-back buffer, and `facts` says what the simulation was when it was recorded. */
static void check_slot(const FrameSlot* slot, const FrameFacts* facts, float* base, float* final_rgba,
                       Measures* m, unsigned char* sheet)
{
    const unsigned char* data = (const unsigned char*)slot->readback_data;
    to_float(data + BASE_OFFSET, base);
    to_float(data + FINAL_OFFSET, final_rgba);
    measure(facts, base, final_rgba, m, sheet);
}

int main(int argc, char** argv)
{
    const char* png = argc > 1 ? argv[1] : "particles_host_vulkan.png";
    App app;
    Scene scene;
    opal_particle_renderer_desc renderer_desc;
    opal_particle_system systems[OPAL_PARTICLE_EXPLOSION_LAYER_COUNT] = {NULL, NULL, NULL};
    opal_particle_renderer renderer = NULL;
    float* base = (float*)malloc(sizeof(float) * 4 * WIDTH * HEIGHT);
    float* final_rgba = (float*)malloc(sizeof(float) * 4 * WIDTH * HEIGHT);
    FrameFacts* facts = (FrameFacts*)malloc(sizeof(FrameFacts) * FRAMES_IN_FLIGHT); /* one per slot */
    unsigned char* sheet = (unsigned char*)calloc((size_t)4 * WIDTH * HEIGHT, 3);
    Measures m;
    uint32_t drawn = 0;
    int ok, frame_number, layer, i;
    memset(&app, 0, sizeof(app));
    memset(&scene, 0, sizeof(scene));
    memset(&m, 0, sizeof(m));
    ok = base && final_rgba && facts && sheet && parse_sheet_frames(argc, argv);
    ok = ok && create_device(&app) && create_frames(&app, COLOR_FORMAT, 2 * PICTURE_BYTES) && make_scene(&app, &scene);
    ok = ok && create_opal_vulkan(&app);

    /* Steps 2 and 3: the explosion preset and a particle renderer on the Vulkan backend
     * (create_explosion in explosion_scene.h; the renderer's creation uploads and waits). */
    ok = ok && create_explosion(&app, systems, &renderer_desc, &renderer);

    /* Step 4: the frames, two in flight. Frame number n (0-based, the simulation's) is host
     * frame n + 1 (app.frame_index, Opal's frame_index). */
    for (frame_number = 0; ok && frame_number < FRAMES; ++frame_number) {
        opal_frame_desc frame;
        float eye[3], target[3];
        /* Waits for the frame two back, then checks it before its slot is reused. */
        FrameSlot* slot = begin_frame(&app);
        FrameFacts* slot_facts = slot ? &facts[slot - app.frames] : NULL;
        if (!slot)
            break;
        if (slot->frame_index)
            check_slot(slot, slot_facts, base, final_rgba, &m, sheet);
        ok = step_explosion(systems);
        camera_at((float)(frame_number + 1) * DT, eye, target);
        ok = ok && record_frame(&app, slot, &scene, renderer, systems, eye, target, &frame, &drawn);
        if (ok)
            note_frame(frame_number, &frame, eye, systems, &renderer_desc, slot_facts);
        ok = ok && submit_frame(&app, slot);
    }
    ok = ok && frame_number == FRAMES;
    /* The last frames in flight, oldest first. */
    ok = ok && finish_frames(&app);
    for (i = FRAMES_IN_FLIGHT - 1; ok && i >= 0; --i) {
        FrameSlot* slot = slot_of(&app, app.frame_index - (uint64_t)i);
        check_slot(slot, &facts[slot - app.frames], base, final_rgba, &m, sheet);
    }

    if (ok) { /* the sheet is written even when a check fails: it shows what went wrong */
        const int passed = report(&m, drawn);
        ok = write_sheet(png, sheet, &m) && passed;
    }
    /* Opal's objects go once the GPU is done with every frame that used them, before the
     * backend (cleanup destroys it). */
    if (app.device)
        vkDeviceWaitIdle(app.device);
    if (renderer)
        opal_particle_renderer_destroy(renderer);
    for (layer = 0; layer < OPAL_PARTICLE_EXPLOSION_LAYER_COUNT; ++layer)
        if (systems[layer])
            opal_particle_system_destroy(systems[layer]); /* before the context */
    destroy_scene(&app, &scene);
    if (!cleanup(&app))
        ok = 0;
    free(base);
    free(final_rgba);
    free(facts);
    free(sheet);
    return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
