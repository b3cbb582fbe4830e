/* osmesa_engine.h — the "engine" side shared by the OpenGL examples: an OpenGL 4.5 core context
 * on OSMesa (headless, llvmpipe), the engine's colour and depth textures, its GL loader behind
 * Opal's signature, the frame description and a PNG dump.
 * Nothing here is Opal's API except create_opal_gl() and describe_frame(): the examples' .c
 * files show the Opal calls.
 * Header-only (static functions) so each example stays one translation unit. */
#ifndef OPAL_EXAMPLES_OSMESA_ENGINE_H
#define OPAL_EXAMPLES_OSMESA_ENGINE_H

#include <opal/opal.h>
#include <opal/opal_gl.h>

#include "example_common.h" /* WIDTH, HEIGHT, opal_ok, create_opal_context, describe_camera, stb */

#include <GL/osmesa.h> /* also includes GL/gl.h and GL/glext.h (the PFNGL...PROC types) */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Everything the "engine" owns. Zero-initialised so cleanup() can run after any failure. */
typedef struct App {
    OSMesaContext gl_context;
    unsigned char* default_framebuffer; /* OSMesa's window stand-in; the targets are textures */
    GLuint color_texture, depth_texture;
    /* GL 1.1 functions are exported by libOSMesa; everything newer comes from the loader, exactly
     * as on GLX/EGL/WGL. */
    PFNGLCREATETEXTURESPROC CreateTextures;
    PFNGLTEXTURESTORAGE2DPROC TextureStorage2D;
    PFNGLGETTEXTUREIMAGEPROC GetTextureImage;
    opal_context context;
    opal_backend backend;
} App;

static int gl_ok(const char* what)
{
    GLenum error = glGetError();
    if (error == GL_NO_ERROR)
        return 1;
    fprintf(stderr, EXAMPLE_NAME ": %s raised GL error 0x%04X\n", what, (unsigned)error);
    return 0;
}

/* Step 1: an OpenGL 4.5 core context, current on this thread. */
static int create_gl_context(App* app)
{
    const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_PROFILE,
                              OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 4,
                              OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
    app->gl_context = OSMesaCreateContextAttribs(attributes, NULL);
    if (!app->gl_context) {
        fprintf(stderr, EXAMPLE_NAME ": OSMesa could not create a GL 4.5 core context\n");
        return 0;
    }
    app->default_framebuffer = (unsigned char*)calloc(16 * 16, 4);
    if (!app->default_framebuffer || !OSMesaMakeCurrent(app->gl_context, app->default_framebuffer, GL_UNSIGNED_BYTE, 16, 16)) {
        fprintf(stderr, EXAMPLE_NAME ": OSMesaMakeCurrent failed\n");
        return 0;
    }
    /* Converting between function pointer types is well defined in C. */
    app->CreateTextures = (PFNGLCREATETEXTURESPROC)OSMesaGetProcAddress("glCreateTextures");
    app->TextureStorage2D = (PFNGLTEXTURESTORAGE2DPROC)OSMesaGetProcAddress("glTextureStorage2D");
    app->GetTextureImage = (PFNGLGETTEXTUREIMAGEPROC)OSMesaGetProcAddress("glGetTextureImage");
    if (!app->CreateTextures || !app->TextureStorage2D || !app->GetTextureImage) {
        fprintf(stderr, EXAMPLE_NAME ": the GL loader lacks the GL 4.5 texture functions\n");
        return 0;
    }
    printf("GL %s / %s\n", (const char*)glGetString(GL_VERSION), (const char*)glGetString(GL_RENDERER));
    return 1;
}

/* Step 2: the engine's render targets. Opal accepts GL_RGBA8, GL_SRGB8_ALPHA8, GL_RGBA16F or
 * GL_RGBA32F colour and GL_DEPTH_COMPONENT16/24/32F, GL_DEPTH24_STENCIL8 or GL_DEPTH32F_STENCIL8
 * depth, with equal sizes. */
static int create_targets(App* app)
{
    app->CreateTextures(GL_TEXTURE_2D, 1, &app->color_texture);
    app->TextureStorage2D(app->color_texture, 1, GL_RGBA8, WIDTH, HEIGHT);
    app->CreateTextures(GL_TEXTURE_2D, 1, &app->depth_texture);
    app->TextureStorage2D(app->depth_texture, 1, GL_DEPTH_COMPONENT32F, WIDTH, HEIGHT);
    return gl_ok("creating the render targets");
}

/* Opal's GL loader callback: the engine's own loader behind Opal's signature. ISO C has no
 * conversion from a function pointer to void*, so the bits are copied; every platform with a
 * GL loader (POSIX dlsym included) represents both alike. */
static void* get_gl_proc_address(const char* name, void* user_data)
{
    OSMESAproc function = OSMesaGetProcAddress(name);
    void* address = NULL;
    (void)user_data;
    if (sizeof(address) != sizeof(function))
        return NULL;
    memcpy(&address, &function, sizeof(address));
    return address;
}

/* Opal's context (warnings and errors logged to stderr) and a GL backend on the engine's
 * current context. */
static int create_opal_gl(App* app)
{
    opal_gl_backend_desc backend_desc;
    int ok = create_opal_context(&app->context); /* example_common.h */
    ok = ok && opal_ok(opal_gl_backend_desc_defaults(&backend_desc), "opal_gl_backend_desc_defaults");
    if (ok)
        backend_desc.get_proc_address = get_gl_proc_address;
    return ok && opal_ok(opal_backend_create_gl(app->context, &backend_desc, &app->backend), "opal_backend_create_gl");
}

/* Describes one frame to Opal: the engine's targets (texture names and their mip-0 size) chained
 * into an opal_frame_desc with the camera at `eye` looking at `target`, and how its depth is laid
 * out (GL's [-1, 1] clip range; camera.h's lens). `targets` must outlive the Opal calls
 * that take `frame`. */
static int describe_frame(const App* app, const float eye[3], const float target[3], opal_gl_frame_targets* targets,
                          opal_frame_desc* frame)
{
    memset(targets, 0, sizeof(*targets));
    targets->header.type = OPAL_STRUCTURE_TYPE_GL_FRAME_TARGETS;
    targets->header.size = sizeof(*targets);
    targets->color_texture = app->color_texture;
    targets->depth_texture = app->depth_texture;
    targets->width = WIDTH;
    targets->height = HEIGHT;
    return describe_camera(eye, target, OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE, targets, frame);
}

/* Reads the colour texture back and writes it as a PNG. GL's texel row 0 is the bottom of the
 * picture, PNG's first row is the top: stb flips while writing. */
static int write_png(App* app, const char* path)
{
    unsigned char* pixels = (unsigned char*)malloc((size_t)WIDTH * HEIGHT * 4);
    int written;
    if (!pixels)
        return 0;
    /* This program never changed the pixel-pack state, and Opal restored what it touched, so the
     * defaults hold (no pack buffer, 4-byte rows). */
    app->GetTextureImage(app->color_texture, 0, GL_RGBA, GL_UNSIGNED_BYTE, WIDTH * HEIGHT * 4, pixels);
    if (!gl_ok("glGetTextureImage")) {
        free(pixels);
        return 0;
    }
    stbi_flip_vertically_on_write(1);
    written = stbi_write_png(path, WIDTH, HEIGHT, 4, pixels, WIDTH * 4);
    free(pixels);
    if (!written) {
        fprintf(stderr, EXAMPLE_NAME ": could not write %s\n", path);
        return 0;
    }
    printf("wrote %s\n", path);
    return 1;
}

/* Step 5: Opal first (it deletes its GL objects, so the context must still be current). */
static void cleanup(App* app)
{
    if (app->backend)
        opal_backend_destroy(app->backend);
    if (app->context)
        opal_context_destroy(app->context);
    if (app->color_texture)
        glDeleteTextures(1, &app->color_texture);
    if (app->depth_texture)
        glDeleteTextures(1, &app->depth_texture);
    if (app->gl_context)
        OSMesaDestroyContext(app->gl_context);
    free(app->default_framebuffer);
}

#endif /* OPAL_EXAMPLES_OSMESA_ENGINE_H */
