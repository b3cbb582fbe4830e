/* particles_host_gl.c — the ParticleFX tutorial: an explosion of dust, fire and smoke drawn as
 * spherical billboards into an OpenGL engine's own HDR colour and depth targets.
 *
 * The steps (the GL context comes from osmesa_engine.h, shared with the other GL examples; the
 * scene's geometry, the camera's flight, the explosion's setup and draws, and the checks do not
 * depend on the backend and are in explosion_scene.h, shared with particles_host_vulkan.c):
 *   1. the engine's scene: a ground plane and an opaque box that stands inside the explosion,
 *      drawn by the engine's own GL program into its own RGBA16F colour + DEPTH32F textures;
 *   2. the explosion preset (opal_particle_explosion_create): three particle systems, dust,
 *      fire and smoke, stepped on the CPU with a fixed time step (opal_particle_system_step);
 *   3. one particle renderer on the GL backend (opal_particle_renderer_create) with an HDR
 *      black-body table (relative luminance: cooling fire dims as a black body does);
 *   4. per frame: the engine draws its scene, then the three layers are drawn in the order
 *      dust, fire, smoke (one opal_particle_renderer_render each, smoke last) with SPHERICAL
 *      billboards, which read the engine's depth texture so the box and the ground cut the
 *      particles softly; the camera flies towards the explosion, climbing, and THROUGH the
 *      rising smoke column.
 * The program checks known answers on the frames it draws (and exits non-zero when one fails):
 *   - no pixel is NaN or infinite;
 *   - the early fireball has bright, warm pixels (R > G > B, R > 1 in linear HDR), and while
 *     the fire is hot its brightest pixel is 0.4 to 1 times what the hottest particle emits
 *     (opal_particle_blackbody_color of the renderer's table times the emission scale);
 *   - the particles cover part of the box (its pixels differ from a particle-free frame);
 *   - ground pixels within 3 m of the box that no particle's billboard quad covers are
 *     bit-identical to the particle-free frame (the renderer touches nothing outside its quads);
 *   - with the eye deep inside a smoke particle, the view is hazed almost everywhere (the
 *     near plane cuts no hole into the billboard).
 * It writes a 2 x 2 contact sheet of four frames, tone mapped, as a PNG to argv[1] (default
 * particles_host_gl.png); argv[2..5] optionally choose the four frames (0..104).
 *
 * Build: cc -std=c99 particles_host_gl.c -lopal -lOSMesa -lm (see examples/CMakeLists.txt). */
#define EXAMPLE_NAME "particles_host_gl"
#include "osmesa_engine.h"
#include "explosion_scene.h" /* the scene, the flight, the explosion and the checks */

#include <opal/opal_gl.h>
#include <opal/opal_particles.h>


/* ---- step 1: the engine's own scene ----------------------------------------------------- */

/* GL functions of the engine (loaded through OSMesa like any GL loader). */
typedef struct EngineGL {
    PFNGLCREATESHADERPROC CreateShader;
    PFNGLSHADERSOURCEPROC ShaderSource;
    PFNGLCOMPILESHADERPROC CompileShader;
    PFNGLGETSHADERIVPROC GetShaderiv;
    PFNGLGETSHADERINFOLOGPROC GetShaderInfoLog;
    PFNGLDELETESHADERPROC DeleteShader;
    PFNGLCREATEPROGRAMPROC CreateProgram;
    PFNGLATTACHSHADERPROC AttachShader;
    PFNGLLINKPROGRAMPROC LinkProgram;
    PFNGLGETPROGRAMIVPROC GetProgramiv;
    PFNGLGETPROGRAMINFOLOGPROC GetProgramInfoLog;
    PFNGLDELETEPROGRAMPROC DeleteProgram;
    PFNGLUSEPROGRAMPROC UseProgram;
    PFNGLGETUNIFORMLOCATIONPROC GetUniformLocation;
    PFNGLPROGRAMUNIFORMMATRIX4FVPROC ProgramUniformMatrix4fv;
    PFNGLPROGRAMUNIFORM3FVPROC ProgramUniform3fv;
    PFNGLCREATEBUFFERSPROC CreateBuffers;
    PFNGLNAMEDBUFFERSTORAGEPROC NamedBufferStorage;
    PFNGLDELETEBUFFERSPROC DeleteBuffers;
    PFNGLCREATEVERTEXARRAYSPROC CreateVertexArrays;
    PFNGLVERTEXARRAYVERTEXBUFFERPROC VertexArrayVertexBuffer;
    PFNGLVERTEXARRAYATTRIBFORMATPROC VertexArrayAttribFormat;
    PFNGLVERTEXARRAYATTRIBBINDINGPROC VertexArrayAttribBinding;
    PFNGLENABLEVERTEXARRAYATTRIBPROC EnableVertexArrayAttrib;
    PFNGLBINDVERTEXARRAYPROC BindVertexArray;
    PFNGLDELETEVERTEXARRAYSPROC DeleteVertexArrays;
    PFNGLCREATEFRAMEBUFFERSPROC CreateFramebuffers;
    PFNGLNAMEDFRAMEBUFFERTEXTUREPROC NamedFramebufferTexture;
    PFNGLBINDFRAMEBUFFERPROC BindFramebuffer;
    PFNGLCLEARNAMEDFRAMEBUFFERFVPROC ClearNamedFramebufferfv;
    PFNGLDELETEFRAMEBUFFERSPROC DeleteFramebuffers;
} EngineGL;

typedef struct Scene {
    EngineGL gl;
    GLuint program, buffer, vao, fbo;
    GLint view_projection_location;
    int vertex_count;
} Scene;

static int load_engine_gl(EngineGL* gl)
{
#define LOAD(field, name)                                                      \
    do {                                                                       \
        OSMESAproc p = OSMesaGetProcAddress(name);                             \
        if (!p) {                                                              \
            fprintf(stderr, EXAMPLE_NAME ": the GL loader lacks %s\n", name);   \
            return 0;                                                          \
        }                                                                      \
        memcpy(&gl->field, &p, sizeof(p));                                     \
    } while (0)
    LOAD(CreateShader, "glCreateShader");
    LOAD(ShaderSource, "glShaderSource");
    LOAD(CompileShader, "glCompileShader");
    LOAD(GetShaderiv, "glGetShaderiv");
    LOAD(GetShaderInfoLog, "glGetShaderInfoLog");
    LOAD(DeleteShader, "glDeleteShader");
    LOAD(CreateProgram, "glCreateProgram");
    LOAD(AttachShader, "glAttachShader");
    LOAD(LinkProgram, "glLinkProgram");
    LOAD(GetProgramiv, "glGetProgramiv");
    LOAD(GetProgramInfoLog, "glGetProgramInfoLog");
    LOAD(DeleteProgram, "glDeleteProgram");
    LOAD(UseProgram, "glUseProgram");
    LOAD(GetUniformLocation, "glGetUniformLocation");
    LOAD(ProgramUniformMatrix4fv, "glProgramUniformMatrix4fv");
    LOAD(ProgramUniform3fv, "glProgramUniform3fv");
    LOAD(CreateBuffers, "glCreateBuffers");
    LOAD(NamedBufferStorage, "glNamedBufferStorage");
    LOAD(DeleteBuffers, "glDeleteBuffers");
    LOAD(CreateVertexArrays, "glCreateVertexArrays");
    LOAD(VertexArrayVertexBuffer, "glVertexArrayVertexBuffer");
    LOAD(VertexArrayAttribFormat, "glVertexArrayAttribFormat");
    LOAD(VertexArrayAttribBinding, "glVertexArrayAttribBinding");
    LOAD(EnableVertexArrayAttrib, "glEnableVertexArrayAttrib");
    LOAD(BindVertexArray, "glBindVertexArray");
    LOAD(DeleteVertexArrays, "glDeleteVertexArrays");
    LOAD(CreateFramebuffers, "glCreateFramebuffers");
    LOAD(NamedFramebufferTexture, "glNamedFramebufferTexture");
    LOAD(BindFramebuffer, "glBindFramebuffer");
    LOAD(ClearNamedFramebufferfv, "glClearNamedFramebufferfv");
    LOAD(DeleteFramebuffers, "glDeleteFramebuffers");
#undef LOAD
    return 1;
}

/* The engine's HDR targets (osmesa_engine.h's create_targets makes 8-bit colour; fire needs
 * values above 1, so this engine keeps RGBA16F). */
static int create_hdr_targets(App* app)
{
    app->CreateTextures(GL_TEXTURE_2D, 1, &app->color_texture);
    app->TextureStorage2D(app->color_texture, 1, GL_RGBA16F, WIDTH, HEIGHT);
    app->CreateTextures(GL_TEXTURE_2D, 1, &app->depth_texture);
    app->TextureStorage2D(app->depth_texture, 1, GL_DEPTH_COMPONENT32F, WIDTH, HEIGHT);
    return gl_ok("creating the HDR render targets");
}
static int make_scene(Scene* s)
{
    static const char* const vertex_source =
        "#version 450 core\n"
        "layout(location = 0) in vec3 position;\n"
        "layout(location = 1) in vec3 normal;\n"
        "layout(location = 2) in vec3 albedo;\n"
        "layout(location = 3) in float id;\n"
        "uniform mat4 view_projection;\n"
        "out vec3 v_normal; out vec3 v_albedo; out float v_id;\n"
        "void main() {\n"
        "    v_normal = normal; v_albedo = albedo; v_id = id;\n"
        "    gl_Position = view_projection * vec4(position, 1.0);\n"
        "}\n";
    /* Lambert under a sun and a constant sky: radiance = albedo (E cos / pi + L_sky). */
    static const char* const fragment_source =
        "#version 450 core\n"
        "uniform vec3 sun_direction; uniform vec3 sun_irradiance; uniform vec3 sky_radiance;\n"
        "in vec3 v_normal; in vec3 v_albedo; in float v_id;\n"
        "layout(location = 0) out vec4 color;\n"
        "void main() {\n"
        "    float cosine = max(dot(normalize(v_normal), normalize(sun_direction)), 0.0);\n"
        "    color = vec4(v_albedo * (sun_irradiance * cosine / 3.14159265 + sky_radiance), v_id);\n"
        "}\n";
    const char* sources[2];
    GLuint shaders[2];
    GLenum stages[2];
    GLint status = 0;
    char log[1024];
    float vertices[SCENE_VERTICES * VERTEX_FLOATS];
    int i;
    sources[0] = vertex_source, sources[1] = fragment_source;
    stages[0] = GL_VERTEX_SHADER, stages[1] = GL_FRAGMENT_SHADER;
    s->program = s->gl.CreateProgram();
    for (i = 0; i < 2; ++i) {
        shaders[i] = s->gl.CreateShader(stages[i]);
        s->gl.ShaderSource(shaders[i], 1, &sources[i], NULL);
        s->gl.CompileShader(shaders[i]);
        s->gl.GetShaderiv(shaders[i], GL_COMPILE_STATUS, &status);
        if (!status) {
            s->gl.GetShaderInfoLog(shaders[i], sizeof(log), NULL, log);
            fprintf(stderr, EXAMPLE_NAME ": engine shader: %s\n", log);
            return 0;
        }
        s->gl.AttachShader(s->program, shaders[i]);
    }
    s->gl.LinkProgram(s->program);
    s->gl.DeleteShader(shaders[0]);
    s->gl.DeleteShader(shaders[1]);
    s->gl.GetProgramiv(s->program, GL_LINK_STATUS, &status);
    if (!status) {
        s->gl.GetProgramInfoLog(s->program, sizeof(log), NULL, log);
        fprintf(stderr, EXAMPLE_NAME ": engine program: %s\n", log);
        return 0;
    }
    s->view_projection_location = s->gl.GetUniformLocation(s->program, "view_projection");
    s->gl.ProgramUniform3fv(s->program, s->gl.GetUniformLocation(s->program, "sun_direction"), 1, sun_direction);
    s->gl.ProgramUniform3fv(s->program, s->gl.GetUniformLocation(s->program, "sun_irradiance"), 1, sun_irradiance);
    s->gl.ProgramUniform3fv(s->program, s->gl.GetUniformLocation(s->program, "sky_radiance"), 1, sky_radiance);

    scene_vertices(vertices); /* explosion_scene.h: the ground and the box */
    s->vertex_count = SCENE_VERTICES;
    s->gl.CreateBuffers(1, &s->buffer);
    s->gl.NamedBufferStorage(s->buffer, (GLsizeiptr)((size_t)s->vertex_count * VERTEX_FLOATS * sizeof(float)),
                             vertices, 0);
    s->gl.CreateVertexArrays(1, &s->vao);
    s->gl.VertexArrayVertexBuffer(s->vao, 0, s->buffer, 0, VERTEX_FLOATS * sizeof(float));
    for (i = 0; i < 4; ++i) {
        static const GLint sizes[4] = {3, 3, 3, 1}, offsets[4] = {0, 3, 6, 9};
        s->gl.EnableVertexArrayAttrib(s->vao, (GLuint)i);
        s->gl.VertexArrayAttribFormat(s->vao, (GLuint)i, sizes[i], GL_FLOAT, GL_FALSE,
                                      (GLuint)(offsets[i] * sizeof(float)));
        s->gl.VertexArrayAttribBinding(s->vao, (GLuint)i, 0);
    }
    return gl_ok("creating the engine's scene");
}

static int attach_targets(Scene* s, const App* app)
{
    s->gl.CreateFramebuffers(1, &s->fbo);
    s->gl.NamedFramebufferTexture(s->fbo, GL_COLOR_ATTACHMENT0, app->color_texture, 0);
    s->gl.NamedFramebufferTexture(s->fbo, GL_DEPTH_ATTACHMENT, app->depth_texture, 0);
    return gl_ok("attaching the engine's targets");
}

static int draw_scene(Scene* s, const opal_frame_desc* frame)
{
    const float sky[4] = {sky_radiance[0], sky_radiance[1], sky_radiance[2], 0.0f}, far_depth = 1.0f;
    float view_projection[16];
    multiply(frame->projection, frame->view, view_projection);
    s->gl.ClearNamedFramebufferfv(s->fbo, GL_COLOR, 0, sky);
    s->gl.ClearNamedFramebufferfv(s->fbo, GL_DEPTH, 0, &far_depth);
    s->gl.BindFramebuffer(GL_FRAMEBUFFER, s->fbo);
    glViewport(0, 0, WIDTH, HEIGHT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glEnable(GL_CULL_FACE);
    s->gl.UseProgram(s->program);
    s->gl.ProgramUniformMatrix4fv(s->program, s->view_projection_location, 1, GL_FALSE, view_projection);
    s->gl.BindVertexArray(s->vao);
    glDrawArrays(GL_TRIANGLES, 0, s->vertex_count);
    s->gl.BindVertexArray(0);
    s->gl.UseProgram(0);
    s->gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    return gl_ok("drawing the engine's scene");
}

static void destroy_scene(Scene* s)
{
    if (s->fbo)
        s->gl.DeleteFramebuffers(1, &s->fbo);
    if (s->vao)
        s->gl.DeleteVertexArrays(1, &s->vao);
    if (s->buffer)
        s->gl.DeleteBuffers(1, &s->buffer);
    if (s->program)
        s->gl.DeleteProgram(s->program);
}

static int read_hdr(App* app, float* rgba)
{
    app->GetTextureImage(app->color_texture, 0, GL_RGBA, GL_FLOAT, WIDTH * HEIGHT * 4 * (int)sizeof(float), rgba);
    return gl_ok("glGetTextureImage");
}

int main(int argc, char** argv)
{
    const char* png = argc > 1 ? argv[1] : "particles_host_gl.png";
    App app;
    Scene scene;
    opal_particle_renderer_desc renderer_desc;
    opal_particle_system systems[OPAL_PARTICLE_EXPLOSION_LAYER_COUNT] = {NULL, NULL, NULL};
    opal_particle_renderer renderer = NULL;
    float* base = (float*)malloc(sizeof(float) * 4 * WIDTH * HEIGHT);
    float* final_rgba = (float*)malloc(sizeof(float) * 4 * WIDTH * HEIGHT);
    FrameFacts* facts = (FrameFacts*)malloc(sizeof(FrameFacts));
    unsigned char* sheet = (unsigned char*)calloc((size_t)4 * WIDTH * HEIGHT, 3);
    Measures m;
    uint32_t drawn = 0;
    int ok, frame_index, layer;
    (void)create_targets; /* osmesa_engine.h's 8-bit targets and PNG dump are not used here */
    (void)write_png;
    memset(&app, 0, sizeof(app));
    memset(&scene, 0, sizeof(scene));
    memset(&m, 0, sizeof(m));
    ok = base && final_rgba && facts && sheet && parse_sheet_frames(argc, argv);
    ok = ok && create_gl_context(&app) && create_hdr_targets(&app) && load_engine_gl(&scene.gl) &&
         make_scene(&scene) && attach_targets(&scene, &app);
    ok = ok && create_opal_gl(&app);

    /* Steps 2 and 3: the explosion preset and a particle renderer on the GL backend
     * (create_explosion in explosion_scene.h). */
    ok = ok && create_explosion(&app, systems, &renderer_desc, &renderer);

    /* Step 4: the frames. GL draws at once, so each frame is checked as soon as it is drawn. */
    for (frame_index = 0; ok && frame_index < FRAMES; ++frame_index) {
        opal_gl_frame_targets targets;
        opal_frame_desc frame;
        float eye[3], target[3];
        ok = step_explosion(systems);
        camera_at((float)(frame_index + 1) * DT, eye, target);
        ok = ok && describe_frame(&app, eye, target, &targets, &frame) && draw_scene(&scene, &frame) &&
             read_hdr(&app, base);
        /* dust, fire, smoke: each layer composited over what is there, smoke last */
        for (layer = 0; ok && layer < OPAL_PARTICLE_EXPLOSION_LAYER_COUNT; ++layer)
            ok = draw_layer(renderer, &frame, systems[layer], layer, &drawn);
        ok = ok && read_hdr(&app, final_rgba);
        if (!ok)
            break;
        note_frame(frame_index, &frame, eye, systems, &renderer_desc, facts);
        measure(facts, base, final_rgba, &m, sheet);
    }

    if (ok) { /* the sheet is written even when a check fails: it shows what went wrong */
        const int passed = report(&m, drawn);
        ok = write_sheet(png, sheet, &m) && passed;
    }
    if (renderer)
        opal_particle_renderer_destroy(renderer); /* before its backend */
    for (layer = 0; layer < OPAL_PARTICLE_EXPLOSION_LAYER_COUNT; ++layer)
        if (systems[layer])
            opal_particle_system_destroy(systems[layer]); /* before the context */
    destroy_scene(&scene);
    cleanup(&app);
    free(base);
    free(final_rgba);
    free(facts);
    free(sheet);
    return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
