/* host_gl_osmesa.c — the OpenGL integration tutorial: a minimal "engine" that owns an OpenGL 4.5
 * core context and its render targets and lets Opal draw into one frame.
 *
 * What an engine has to do, in order (steps 1 and 2, the engine's own GL work, are in
 * osmesa_engine.h, shared with the other GL example; the Opal steps are below):
 *   1. create an OpenGL 4.5 core context and make it current (here OSMesa, so the program runs
 *      headless on llvmpipe; GLX, EGL, WGL or SDL contexts work the same way);
 *   2. create its render targets as immutable GL_TEXTURE_2D textures: a colour texture and a
 *      depth texture (Opal attaches them to a framebuffer of its own; the engine's framebuffer
 *      bindings are never touched);
 *   3. create an Opal context and a GL backend, handing Opal the engine's GL loader: Opal loads
 *      every GL function it uses through it and does not link libGL;
 *   4. each frame: describe the targets in an opal_gl_frame_targets, chain it into an
 *      opal_frame_desc with the camera, and call Opal's render functions (here the built-in test
 *      scene). Opal draws immediately on the current context and restores every GL state it
 *      changed (the list is in opal_gl.h), so the engine's own rendering continues unaffected;
 *   5. destroy the backend while the context is still current, then the Opal context, then the
 *      engine's own objects.
 *
 * This program renders OPAL_TEST_SCENE_LIT_MESH at 320x240, reads the colour texture back and
 * writes an upright PNG to argv[1] (default host_gl_osmesa.png). It exits non-zero on any
 * failure and prints Opal's message.
 *
 * Build: cc -std=c99 host_gl_osmesa.c -lopal -lOSMesa -lm (see examples/CMakeLists.txt). */
#define EXAMPLE_NAME "host_gl_osmesa"
#include "osmesa_engine.h" /* steps 1 and 2 and the engine's helpers: context, textures, loader */

#include <opal/opal_gl.h>

/* Step 3, the Opal context and a GL backend on the current context, is create_opal_gl in
 * osmesa_engine.h (the other GL examples share it). */

/* Step 4: one frame. */
static int render_frame(App* app)
{
    const float eye[3] = {2.4f, 2.0f, 3.2f}, target[3] = {0.0f, 0.3f, 0.0f};
    const float sky[4] = {0.16f, 0.22f, 0.32f, 1.0f};
    opal_gl_frame_targets targets;
    opal_frame_desc frame;
    opal_test_scene_desc scene;

    /* The targets of this frame and the camera (describe_frame in osmesa_engine.h: an
     * opal_gl_frame_targets with the texture names and size, chained into an opal_frame_desc
     * with view, projection and GL's [-1, 1] clip depth). */
    if (!describe_frame(app, eye, target, &targets, &frame))
        return 0;

    /* The built-in integration check: if this looks right, Opal sees the targets and camera. */
    if (!opal_ok(opal_test_scene_desc_defaults(&scene), "opal_test_scene_desc_defaults"))
        return 0;
    scene.scene = OPAL_TEST_SCENE_LIT_MESH;
    scene.clear = 1;
    memcpy(scene.clear_color, sky, sizeof(sky));
    return opal_ok(opal_test_scene_render(app->backend, &frame, &scene), "opal_test_scene_render");
}

/* Step 5, cleanup(), is in osmesa_engine.h: Opal first (it deletes its GL objects, so the context
 * must still be current), then the engine's objects. */

int main(int argc, char** argv)
{
    const char* path = argc > 1 ? argv[1] : "host_gl_osmesa.png";
    App app;
    int ok;
    memset(&app, 0, sizeof(app));
    ok = create_gl_context(&app) && create_targets(&app) && create_opal_gl(&app) && render_frame(&app) &&
         write_png(&app, path);
    cleanup(&app);
    return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
