/* A host built against a frozen copy of Opal's public headers as released (tests/abi/frozen/
 * <version>/), run against the library of today: every defaults function, creation, a render on
 * the null backend and destruction must work, and no call may write past the end of a struct as
 * that older host compiled it (CANARY bytes follow every struct and are checked after every
 * call). C99; it sees only the frozen headers. Prints one line per check and exits non-zero on
 * the first failure. */
#include <opal/opal.h>
#include <opal/opal_gl.h>
#include <opal/opal_particles.h>
#include <opal/opal_prt.h>
#include <opal/opal_vulkan.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CANARY 0xA5u
#define CANARY_BYTES 256u

static int g_checks = 0;

static void fail(const char* what) {
    fprintf(stderr, "FAIL: %s (last error: %s)\n", what, opal_get_last_error_message());
    exit(1);
}

static void check(int condition, const char* what) {
    ++g_checks;
    if (!condition) fail(what);
}

/* A struct of `size` bytes followed by canary bytes. */
static unsigned char* guarded(size_t size) {
    unsigned char* block = (unsigned char*)malloc(size + CANARY_BYTES);
    if (!block) fail("malloc");
    memset(block, 0x3C, size);
    memset(block + size, CANARY, CANARY_BYTES);
    return block;
}

static void check_canary(const unsigned char* block, size_t size, const char* what) {
    size_t i;
    for (i = 0; i < CANARY_BYTES; ++i)
        if (block[size + i] != CANARY) {
            fprintf(stderr, "FAIL: %s wrote byte %u past the end of the %u-byte struct this host compiled\n", what,
                    (unsigned)i, (unsigned)size);
            exit(1);
        }
    ++g_checks;
}

/* Calls FN on a guarded T, checks the result, the canaries and that header.size is this host's
 * sizeof(T), then copies the struct into OUT. */
#define DEFAULTS(FN, T, OUT)                                                             \
    do {                                                                                 \
        unsigned char* block_ = guarded(sizeof(T));                                      \
        check(FN((T*)block_) == OPAL_OK, #FN);                                           \
        check_canary(block_, sizeof(T), #FN);                                            \
        check(((T*)block_)->header.size == sizeof(T), #FN " writes this host's size");  \
        memcpy(&(OUT), block_, sizeof(T));                                               \
        free(block_);                                                                    \
    } while (0)

int main(void) {
    opal_context_desc context_desc;
    opal_null_backend_desc null_desc;
    opal_gl_backend_desc gl_desc;
    opal_vulkan_backend_desc vulkan_desc;
    opal_frame_desc frame;
    opal_test_scene_desc scene;
    opal_particle_optics_desc optics;
    opal_particle_dynamics dynamics;
    opal_particle_system_desc system_desc;
    opal_particle_emitter_desc emitter;
    opal_particle_explosion_desc explosion;
    opal_particle_detail_volume_desc volume;
    opal_particle_detail_texture_desc texture;
    opal_particle_heat_shimmer_desc shimmer;
    opal_particle_draw_desc draw;
    opal_prt_render_desc prt_render;
    opal_context context = NULL;
    opal_backend backend = NULL;
    opal_particle_system system = NULL;
    opal_particle_renderer renderer = NULL;
    opal_particle_renderer_desc renderer_desc;
    opal_vulkan_frame_targets* targets;
    unsigned char* targets_block;
    float x[2] = {0.0f, 0.5f}, y[2] = {0.0f, 0.2f}, z[2] = {-5.0f, -6.0f};
    float radius[2] = {1.0f, 0.5f}, extinction[2] = {1.0f, 2.0f}, albedo[2] = {0.5f, 0.7f};

    printf("library %u.%u.%u, host headers %u.%u.%u\n", OPAL_VERSION_GET_MAJOR(opal_get_version()),
           OPAL_VERSION_GET_MINOR(opal_get_version()), OPAL_VERSION_GET_PATCH(opal_get_version()),
           OPAL_VERSION_MAJOR, OPAL_VERSION_MINOR, OPAL_VERSION_PATCH);

    DEFAULTS(opal_context_desc_defaults, opal_context_desc, context_desc);
    DEFAULTS(opal_null_backend_desc_defaults, opal_null_backend_desc, null_desc);
    DEFAULTS(opal_gl_backend_desc_defaults, opal_gl_backend_desc, gl_desc);
    DEFAULTS(opal_vulkan_backend_desc_defaults, opal_vulkan_backend_desc, vulkan_desc);
    DEFAULTS(opal_frame_desc_defaults, opal_frame_desc, frame);
    DEFAULTS(opal_test_scene_desc_defaults, opal_test_scene_desc, scene);
    DEFAULTS(opal_particle_optics_desc_defaults, opal_particle_optics_desc, optics);
    DEFAULTS(opal_particle_dynamics_defaults, opal_particle_dynamics, dynamics);
    DEFAULTS(opal_particle_system_desc_defaults, opal_particle_system_desc, system_desc);
    DEFAULTS(opal_particle_emitter_desc_defaults, opal_particle_emitter_desc, emitter);
    DEFAULTS(opal_particle_explosion_desc_defaults, opal_particle_explosion_desc, explosion);
    DEFAULTS(opal_particle_detail_volume_desc_defaults, opal_particle_detail_volume_desc, volume);
    DEFAULTS(opal_particle_detail_texture_desc_defaults, opal_particle_detail_texture_desc, texture);
    DEFAULTS(opal_particle_heat_shimmer_desc_defaults, opal_particle_heat_shimmer_desc, shimmer);
    DEFAULTS(opal_particle_draw_desc_defaults, opal_particle_draw_desc, draw);
    DEFAULTS(opal_prt_render_desc_defaults, opal_prt_render_desc, prt_render);
    check(frame.view[0] == 1.0f && frame.view[5] == 1.0f && frame.projection[15] == 1.0f, "frame defaults: identity");
    check(shimmer.strength == 4.0f, "heat shimmer default strength");
    check(prt_render.exposure == 1.0f, "PRT render default exposure");
    (void)gl_desc;
    (void)vulkan_desc;
    (void)optics;
    (void)volume;
    (void)texture;
    (void)explosion;

    /* Creation with the older structs. */
    check(opal_context_create(&context_desc, &context) == OPAL_OK, "opal_context_create");
    check(opal_backend_create_null(context, &null_desc, &backend) == OPAL_OK, "opal_backend_create_null");
    system_desc.capacity = 64;
    system_desc.dynamics = &dynamics;
    check(opal_particle_system_create(context, &system_desc, &system) == OPAL_OK,
          "opal_particle_system_create");
    check(opal_particle_system_add_emitter(system, &emitter, NULL) == OPAL_OK, "opal_particle_system_add_emitter");
    check(opal_particle_system_step(system, 1.0f / 30.0f) == OPAL_OK, "opal_particle_system_step");
    memset(&renderer_desc, 0, sizeof(renderer_desc));
    renderer_desc.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC;
    renderer_desc.header.size = sizeof(renderer_desc);
    check(opal_particle_renderer_create(backend, &renderer_desc, &renderer) == OPAL_OK,
          "opal_particle_renderer_create");

    /* Renders on the null backend, with the older Vulkan target struct chained (the null backend
     * validates either backend's struct), behind canaries. */
    targets_block = guarded(sizeof(opal_vulkan_frame_targets));
    targets = (opal_vulkan_frame_targets*)targets_block;
    memset(targets, 0, sizeof(*targets));
    targets->header.type = OPAL_STRUCTURE_TYPE_VULKAN_FRAME_TARGETS;
    targets->header.size = sizeof(*targets);
    targets->command_buffer = (VkCommandBuffer)(uintptr_t)0x1000;
    targets->color.image = (VkImage)(uintptr_t)0x2000;
    targets->color.view = (VkImageView)(uintptr_t)0x2001;
    targets->color.format = VK_FORMAT_R8G8B8A8_UNORM;
    targets->color.layout_before = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    targets->color.layout_after = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    targets->color.width = 32;
    targets->color.height = 32;
    targets->depth = targets->color;
    targets->depth.image = (VkImage)(uintptr_t)0x3000;
    targets->depth.view = (VkImageView)(uintptr_t)0x3001;
    targets->depth.format = VK_FORMAT_D32_SFLOAT;
    targets->depth.layout_before = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    targets->depth.layout_after = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    frame.header.next = targets;
    check(opal_test_scene_render(backend, &frame, &scene) == OPAL_OK, "opal_test_scene_render (null backend)");
    draw.count = 2;
    draw.position_x = x;
    draw.position_y = y;
    draw.position_z = z;
    draw.radius = radius;
    draw.extinction = extinction;
    draw.albedo = albedo;
    check(opal_particle_renderer_render(renderer, &frame, &draw) == OPAL_OK, "opal_particle_renderer_render");
    check(opal_particle_renderer_apply_heat_shimmer(renderer, &frame, &shimmer) == OPAL_OK,
          "opal_particle_renderer_apply_heat_shimmer");
    check_canary(targets_block, sizeof(opal_vulkan_frame_targets), "the renders (opal_vulkan_frame_targets)");
    free(targets_block);

    /* A bad call still names its problem with a stable id. */
    check(opal_particle_system_step(system, -1.0f) == OPAL_ERROR_INVALID_ARGUMENT, "a negative step is refused");
    check(opal_get_last_message_id() != OPAL_MESSAGE_NONE, "the refusal has a message id");

    check(opal_particle_renderer_destroy(renderer) == OPAL_OK, "opal_particle_renderer_destroy");
    check(opal_particle_system_destroy(system) == OPAL_OK, "opal_particle_system_destroy");
    check(opal_backend_destroy(backend) == OPAL_OK, "opal_backend_destroy");
    check(opal_context_destroy(context) == OPAL_OK, "opal_context_destroy");
    printf("%d passed, 0 failed\n", g_checks);
    return 0;
}
