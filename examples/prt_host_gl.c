/* prt_host_gl.c — the PrtLighting tutorial: bake, save, load and render precomputed radiance
 * transfer in an OpenGL engine.
 *
 * The steps (the engine's own GL context and textures come from osmesa_engine.h, shared with
 * host_gl_osmesa.c; steps 1 to 3 and the lighting do not depend on the backend and are in
 * prt_scene.h, shared with prt_host_vulkan.c):
 *   1. the engine's mesh: a sphere resting on a floor (made here; a real engine has its own);
 *   2. bake its per-vertex diffuse transfer on the CPU with shadows (opal_prt_bake_diffuse);
 *   3. store mesh + transfer in a PRT asset and save it as a .opalprt file (opal_prt_asset_*);
 *   4. at "load time", read the file back and create a lighting object from it that draws
 *      the ENGINE'S OWN vertex buffer (interleaved position + normal, as the engine keeps its
 *      meshes) and index buffer: opal_prt_asset_lighting_desc gives the asset's desc, an
 *      opal_prt_host_geometry chained into it names the engine's buffers, and
 *      opal_prt_lighting_create uploads only the transfer and albedos
 *      (opal_prt_lighting_create_from_asset would upload the asset's own copy of the mesh);
 *   5. per frame, set the lighting (a sky hemisphere plus a sun disc, projected into SH) and
 *      draw into the engine's colour and depth textures (opal_prt_lighting_render).
 * Then it reads the picture back, checks that the floor is darker in the sphere's contact shadow
 * than in the open (the transfer really carries visibility), and writes an upright PNG to
 * argv[1]; the .opalprt goes to argv[2] (default prt_host_gl.opalprt). Exit status non-zero on
 * any failure, with Opal's message.
 *
 * Build: cc -std=c99 prt_host_gl.c -lopal -lOSMesa -lm (see examples/CMakeLists.txt). */
#define EXAMPLE_NAME "prt_host_gl"
#include "osmesa_engine.h"

#include "prt_scene.h" /* steps 1 to 3, load_lighting, the lighting and the check */

#include <opal/opal_gl.h>
#include <opal/opal_prt.h>

/* Step 4a: the engine's mesh in its own GL buffer (prt_scene.h's interleave_mesh: 24-byte
 * vertices, position and normal, then the 32-bit indices). A real engine already has this
 * buffer. Step 4b, load_lighting, is in prt_scene.h: only the handle it takes is GL's. */
static int upload_engine_mesh(const Mesh* mesh, GLuint* buffer, size_t* size, size_t* index_offset)
{
    PFNGLCREATEBUFFERSPROC CreateBuffers = (PFNGLCREATEBUFFERSPROC)OSMesaGetProcAddress("glCreateBuffers");
    PFNGLNAMEDBUFFERSTORAGEPROC BufferStorage = (PFNGLNAMEDBUFFERSTORAGEPROC)OSMesaGetProcAddress("glNamedBufferStorage");
    unsigned char* bytes = interleave_mesh(mesh, size, index_offset);
    if (!bytes || !CreateBuffers || !BufferStorage) {
        free(bytes);
        return 0;
    }
    CreateBuffers(1, buffer);
    BufferStorage(*buffer, (GLsizeiptr)*size, bytes, 0);
    free(bytes);
    return gl_ok("creating the engine's mesh buffer");
}

/* Step 5: lighting and one frame. */
static int render_frame(App* app, opal_prt_lighting lighting, opal_frame_desc* frame)
{
    const float background[4] = {0.05f, 0.06f, 0.08f, 1.0f};
    opal_gl_frame_targets targets;
    opal_prt_render_desc draw;
    if (!set_sky_and_sun(lighting, 1))
        return 0;

    /* The engine clears its own targets (Opal's draw only depth-tests against them). */
    {
        GLuint fbo = 0;
        PFNGLCREATEFRAMEBUFFERSPROC CreateFramebuffers =
            (PFNGLCREATEFRAMEBUFFERSPROC)OSMesaGetProcAddress("glCreateFramebuffers");
        PFNGLNAMEDFRAMEBUFFERTEXTUREPROC FramebufferTexture =
            (PFNGLNAMEDFRAMEBUFFERTEXTUREPROC)OSMesaGetProcAddress("glNamedFramebufferTexture");
        PFNGLCLEARNAMEDFRAMEBUFFERFVPROC ClearNamed =
            (PFNGLCLEARNAMEDFRAMEBUFFERFVPROC)OSMesaGetProcAddress("glClearNamedFramebufferfv");
        PFNGLDELETEFRAMEBUFFERSPROC DeleteFramebuffers =
            (PFNGLDELETEFRAMEBUFFERSPROC)OSMesaGetProcAddress("glDeleteFramebuffers");
        const float depth_one = 1.0f;
        if (!CreateFramebuffers || !FramebufferTexture || !ClearNamed || !DeleteFramebuffers)
            return 0;
        CreateFramebuffers(1, &fbo);
        FramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, app->color_texture, 0);
        FramebufferTexture(fbo, GL_DEPTH_ATTACHMENT, app->depth_texture, 0);
        ClearNamed(fbo, GL_COLOR, 0, background);
        ClearNamed(fbo, GL_DEPTH, 0, &depth_one);
        DeleteFramebuffers(1, &fbo);
        if (!gl_ok("clearing the targets"))
            return 0;
    }

    if (!describe_frame(app, prt_eye, prt_target, &targets, frame))
        return 0;
    if (!opal_ok(opal_prt_render_desc_defaults(&draw), "opal_prt_render_desc_defaults"))
        return 0;
    draw.exposure = 1.0f; /* a linear scale into the 8-bit target; tone mapping is the engine's */
    return opal_ok(opal_prt_lighting_render(lighting, frame, &draw), "opal_prt_lighting_render");
}

/* The check (prt_scene.h's check_shadow) on the picture read back. */
static int check_frame(App* app, const opal_frame_desc* frame)
{
    unsigned char* pixels = (unsigned char*)malloc((size_t)WIDTH * HEIGHT * 4);
    double shadow = 0.0, open = 0.0;
    int ok;
    if (!pixels)
        return 0;
    app->GetTextureImage(app->color_texture, 0, GL_RGBA, GL_UNSIGNED_BYTE, WIDTH * HEIGHT * 4, pixels);
    ok = gl_ok("glGetTextureImage") && check_shadow(pixels, frame, &shadow, &open);
    free(pixels);
    printf("floor brightness: %.1f in the contact shadow, %.1f in the open (%s)\n", shadow, open,
           ok ? "shadowed, as baked" : "NOT shadowed");
    return ok;
}

int main(int argc, char** argv)
{
    const char* png = argc > 1 ? argv[1] : "prt_host_gl.png";
    const char* asset_path = argc > 2 ? argv[2] : "prt_host_gl.opalprt";
    App app;
    Mesh mesh;
    opal_prt_lighting lighting = NULL;
    opal_frame_desc frame;
    GLuint engine_buffer = 0;
    size_t buffer_size = 0, index_offset = 0;
    int ok;
    memset(&app, 0, sizeof(app));
    memset(&mesh, 0, sizeof(mesh));
    ok = create_gl_context(&app) && create_targets(&app) && make_mesh(&mesh);
    ok = ok && create_opal_gl(&app);
    ok = ok && bake_and_save(app.context, &mesh, asset_path);
    ok = ok && upload_engine_mesh(&mesh, &engine_buffer, &buffer_size, &index_offset);
    ok = ok && load_lighting(app.context, app.backend, asset_path, engine_buffer, buffer_size, index_offset, &lighting);
    ok = ok && render_frame(&app, lighting, &frame) && check_frame(&app, &frame) && write_png(&app, png);
    if (lighting)
        opal_prt_lighting_destroy(lighting); /* before its backend, and before the engine's buffer */
    if (engine_buffer) {
        PFNGLDELETEBUFFERSPROC DeleteBuffers = (PFNGLDELETEBUFFERSPROC)OSMesaGetProcAddress("glDeleteBuffers");
        if (DeleteBuffers)
            DeleteBuffers(1, &engine_buffer);
    }
    free_mesh(&mesh);
    cleanup(&app);
    return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
