/* particles_host_gl.c — the ParticleFX tutorial: an explosion of dust, fire and smoke drawn as
 * spherical billboards into an OpenGL engine's own HDR colour and depth targets.
 *
 * The steps (the GL context comes from osmesa_engine.h, shared with the other GL examples):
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

#include <opal/opal_gl.h>
#include <opal/opal_particles.h>

#define DT (1.0f / 30.0f) /* the fixed time step: one simulation step per frame */
#define FRAMES 105        /* 3.5 seconds */
#define SHEET_FRAMES 4
#define NEAR_PLANE 0.1f   /* describe_frame's planes and field of view */
#define FAR_PLANE 50.0f
#define FOV_Y 0.8f
#define FIRE_EMISSION_SCALE 3.0f /* fire luminance 3 at the black-body table's 2000 K reference */

/* Frames of the contact sheet: the ignition flash beside the box, the cooling fireball, the
 * smoke column over the dust, and inside the smoke column. */
static int sheet_frames[SHEET_FRAMES] = {9, 24, 45, 78}; /* argv[2..5] may choose others */

/* The scene: the explosion's ground point is the origin; the box stands beside it so that
 * its corner is inside the fireball. */
static const float box_min[3] = {0.0f, 0.0f, 0.35f}, box_max[3] = {1.5f, 1.3f, 1.85f};
static const float sun_direction[3] = {-0.45f, 0.8f, 0.4f}; /* towards the sun, world space */
static const float sun_irradiance[3] = {3.2f, 3.0f, 2.6f};
static const float sky_radiance[3] = {0.30f, 0.36f, 0.46f};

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

/* Vertex: position, normal, albedo, material id (written to alpha: 1 ground, 2 box). */
#define VERTEX_FLOATS 10

static float* put_quad(float* v, const float a[3], const float b[3], const float c[3], const float d[3],
                       const float normal[3], const float albedo[3], float id)
{
    const float* corners[6];
    int i, k;
    corners[0] = a, corners[1] = b, corners[2] = c, corners[3] = a, corners[4] = c, corners[5] = d;
    for (i = 0; i < 6; ++i) {
        for (k = 0; k < 3; ++k) {
            v[k] = corners[i][k];
            v[3 + k] = normal[k];
            v[6 + k] = albedo[k];
        }
        v[9] = id;
        v += VERTEX_FLOATS;
    }
    return v;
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
    float vertices[(2 + 5 * 2) * 3 * VERTEX_FLOATS], *v = vertices;
    const float ground_albedo[3] = {0.30f, 0.33f, 0.28f}, box_albedo[3] = {0.55f, 0.56f, 0.6f};
    const float g = 30.0f; /* the ground reaches 30 m in every direction */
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

    { /* the ground, counter-clockwise seen from above */
        const float a[3] = {-g, 0, -g}, b[3] = {-g, 0, g}, c[3] = {g, 0, g}, d[3] = {g, 0, -g}, n[3] = {0, 1, 0};
        v = put_quad(v, a, b, c, d, n, ground_albedo, 1.0f);
    }
    { /* the box's four sides and top, counter-clockwise seen from outside */
        const float* lo = box_min;
        const float* hi = box_max;
        const float p000[3] = {lo[0], lo[1], lo[2]}, p100[3] = {hi[0], lo[1], lo[2]};
        const float p010[3] = {lo[0], hi[1], lo[2]}, p110[3] = {hi[0], hi[1], lo[2]};
        const float p001[3] = {lo[0], lo[1], hi[2]}, p101[3] = {hi[0], lo[1], hi[2]};
        const float p011[3] = {lo[0], hi[1], hi[2]}, p111[3] = {hi[0], hi[1], hi[2]};
        const float nx[3] = {-1, 0, 0}, px[3] = {1, 0, 0}, nz[3] = {0, 0, -1}, pz[3] = {0, 0, 1}, py[3] = {0, 1, 0};
        v = put_quad(v, p000, p001, p011, p010, nx, box_albedo, 2.0f);
        v = put_quad(v, p101, p100, p110, p111, px, box_albedo, 2.0f);
        v = put_quad(v, p100, p000, p010, p110, nz, box_albedo, 2.0f);
        v = put_quad(v, p001, p101, p111, p011, pz, box_albedo, 2.0f);
        v = put_quad(v, p010, p011, p111, p110, py, box_albedo, 2.0f);
    }
    s->vertex_count = (int)((v - vertices) / VERTEX_FLOATS);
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

static void multiply(const float a[16], const float b[16], float out[16])
{
    int c, r, k;
    for (c = 0; c < 4; ++c)
        for (r = 0; r < 4; ++r) {
            float sum = 0.0f;
            for (k = 0; k < 4; ++k)
                sum += a[k * 4 + r] * b[c * 4 + k];
            out[c * 4 + r] = sum;
        }
}

/* The engine's frame: clear (sky, alpha 0 = "no surface"), then ground and box, depth-tested. */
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

/* ---- steps 2 to 4: the explosion --------------------------------------------------------- */

/* The camera's flight: straight over the ground towards the explosion, climbing ever faster
 * (height quadratic in time) so that it enters the rising smoke column at about 4.8 m near
 * t = 2.6 s and leaves it on the far side. It looks along its flight, pitched 20 degrees down. */
static void camera_at(float t, float eye[3], float target[3])
{
    const float start[3] = {-9.0f, 1.6f, 7.0f}, crossing[3] = {0.7f, 4.8f, 0.1f}, crossing_time = 2.6f;
    const float u = t / crossing_time, heading[2] = {crossing[0] - start[0], crossing[2] - start[2]};
    const float horizontal_speed = sqrtf(heading[0] * heading[0] + heading[1] * heading[1]) / crossing_time;
    const float climb = 2.0f * (crossing[1] - start[1]) * u / crossing_time; /* dy/dt */
    const float pitch = atanf(climb / horizontal_speed) - 0.35f;
    const float length = sqrtf(heading[0] * heading[0] + heading[1] * heading[1]);
    eye[0] = start[0] + u * heading[0];
    eye[1] = start[1] + u * u * (crossing[1] - start[1]);
    eye[2] = start[2] + u * heading[1];
    target[0] = eye[0] + cosf(pitch) * heading[0] / length;
    target[1] = eye[1] + sinf(pitch);
    target[2] = eye[2] + cosf(pitch) * heading[1] / length;
}

/* One layer's draw: always start from the defaults (fields appended later keep their
 * documented defaults), then the simulation's view fills the batch. */
static int draw_layer(opal_particle_renderer renderer, const opal_frame_desc* frame, opal_particle_system system,
                      int layer, uint32_t* drawn)
{
    /* The dust's albedo is a grey 0.9; its sandy colour is given here as a tint of the light
     * it scatters (colour = albedo * tint * (E p + L_ambient) is linear in E and L). */
    const float sand[3] = {0.75f, 0.52f, 0.30f};
    opal_particle_view view;
    opal_particle_draw_desc desc;
    int i;
    memset(&view, 0, sizeof(view));
    view.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_VIEW;
    view.header.size = sizeof(view);
    if (!opal_ok(opal_particle_system_get_view(system, &view), "opal_particle_system_get_view") ||
        !opal_ok(opal_particle_draw_desc_defaults(&desc), "opal_particle_draw_desc_defaults"))
        return 0;
    desc.count = view.count;
    desc.kind = view.kind;
    desc.billboard_mode = OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL;
    desc.phase_function = OPAL_PARTICLE_PHASE_FUNCTION_HENYEY_GREENSTEIN;
    desc.phase_g = 0.3f;
    desc.position_x = view.position_x;
    desc.position_y = view.position_y;
    desc.position_z = view.position_z;
    desc.radius = view.radius;
    desc.extinction = view.extinction;
    desc.albedo = view.albedo;
    desc.temperature = view.temperature;
    if (view.kind == OPAL_PARTICLE_KIND_FIRE) {
        desc.emission_scale = FIRE_EMISSION_SCALE;
    } else {
        for (i = 0; i < 3; ++i) {
            const float tint = layer == OPAL_PARTICLE_EXPLOSION_DUST ? sand[i] : 1.0f;
            desc.light_direction[i] = sun_direction[i];
            desc.light_irradiance[i] = sun_irradiance[i] * tint;
            desc.ambient_radiance[i] = sky_radiance[i] * tint;
        }
    }
    *drawn += view.count;
    return opal_ok(opal_particle_renderer_render(renderer, frame, &desc), "opal_particle_renderer_render");
}

static int read_hdr(App* app, float* rgba)
{
    app->GetTextureImage(app->color_texture, 0, GL_RGBA, GL_FLOAT, WIDTH * HEIGHT * 4 * (int)sizeof(float), rgba);
    return gl_ok("glGetTextureImage");
}

/* ---- the checks ---------------------------------------------------------------------------- */

typedef struct Measures {
    long non_finite;           /* NaN or infinite channels over every frame */
    long warm_pixels;          /* fireball frames: R > G > B, R > 1, brighter than the scene */
    float brightest_fire;      /* largest R among them */
    /* frames of hot fire: the brightest pixel's R over the hottest fire particle's emitted R
     * (emission_scale * the black-body colour): least and largest ratio over the frames. At most
     * 1, as "over" makes every pixel a weighted mean of sources (whose weights sum to <= 1) and
     * the scene and the lit smoke are far dimmer; well above 0 where the fireball is dense. */
    double fire_ratio_min, fire_ratio_max;
    double box_covered;        /* largest fraction of box pixels the particles changed */
    int box_frame;
    long ground_clear_pixels;  /* ground pixels within 3 m of the box outside every billboard quad */
    double ground_clear_diff;  /* their largest |difference| to the particle-free frame */
    double inside_hazed;       /* frames with the eye inside a smoke particle: least hazed fraction */
    int inside_frames;
} Measures;

static void transform_point(const float m[16], const float p[3], float out[3])
{
    int r;
    for (r = 0; r < 3; ++r)
        out[r] = m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r];
}

/* Marks the pixels each billboard quad may touch: SPHERICAL quads are squares of half size r
 * facing the camera at view depth d - r, d = -z of the centre (the quad is pulled towards the
 * eye). Returns 0 when a quad reaches the near plane (then every pixel may be touched). */
static int mark_quads(const opal_frame_desc* frame, opal_particle_system* systems, unsigned char* mask)
{
    const float focal = 1.0f / tanf(0.5f * FOV_Y), aspect = (float)WIDTH / (float)HEIGHT;
    int layer;
    uint32_t i;
    memset(mask, 0, (size_t)WIDTH * HEIGHT);
    for (layer = 0; layer < OPAL_PARTICLE_EXPLOSION_LAYER_COUNT; ++layer) {
        opal_particle_view view;
        memset(&view, 0, sizeof(view));
        view.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_VIEW;
        view.header.size = sizeof(view);
        if (opal_particle_system_get_view(systems[layer], &view) != OPAL_OK)
            return 0;
        for (i = 0; i < view.count; ++i) {
            const float p[3] = {view.position_x[i], view.position_y[i], view.position_z[i]};
            const float r = view.radius[i];
            float c[3], depth;
            int x0, x1, y0, y1, x, y;
            transform_point(frame->view, p, c);
            depth = -c[2] - r;
            if (depth <= NEAR_PLANE * 1.5f) {
                if (-c[2] + r > NEAR_PLANE)
                    return 0; /* reaches the near plane: anything may be touched */
                continue;     /* wholly behind the eye */
            }
            /* pixel x = (ndc + 1) / 2 * WIDTH, ndc = focal / aspect * x / depth; 2 pixels margin */
            x0 = (int)floorf(((c[0] - r) * focal / aspect / depth + 1.0f) * 0.5f * WIDTH) - 2;
            x1 = (int)ceilf(((c[0] + r) * focal / aspect / depth + 1.0f) * 0.5f * WIDTH) + 2;
            y0 = (int)floorf(((c[1] - r) * focal / depth + 1.0f) * 0.5f * HEIGHT) - 2;
            y1 = (int)ceilf(((c[1] + r) * focal / depth + 1.0f) * 0.5f * HEIGHT) + 2;
            for (y = y0 < 0 ? 0 : y0; y < HEIGHT && y <= y1; ++y)
                for (x = x0 < 0 ? 0 : x0; x < WIDTH && x <= x1; ++x)
                    mask[y * WIDTH + x] = 1;
        }
    }
    return 1;
}

/* The red channel the hottest live fire particle emits: emission_scale times the colour of
 * the renderer's black-body table (the same desc: its range clamps the temperature). */
static float hottest_fire_emission(opal_particle_system fire, const opal_particle_renderer_desc* renderer_desc)
{
    opal_particle_view view;
    opal_particle_blackbody_table_desc table;
    float hottest = 0.0f, rgb[3];
    uint32_t i;
    memset(&view, 0, sizeof(view));
    view.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_VIEW;
    view.header.size = sizeof(view);
    if (opal_particle_system_get_view(fire, &view) != OPAL_OK || view.count == 0)
        return 0.0f;
    for (i = 0; i < view.count; ++i)
        hottest = view.temperature[i] > hottest ? view.temperature[i] : hottest;
    hottest = hottest < renderer_desc->min_temperature ? renderer_desc->min_temperature : hottest;
    hottest = hottest > renderer_desc->max_temperature ? renderer_desc->max_temperature : hottest;
    memset(&table, 0, sizeof(table));
    table.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_BLACKBODY_TABLE_DESC;
    table.header.size = sizeof(table);
    table.scale = renderer_desc->blackbody_scale;
    table.texel_count = OPAL_PARTICLE_RENDER_BLACKBODY_TEXELS;
    table.min_temperature = renderer_desc->min_temperature;
    table.max_temperature = renderer_desc->max_temperature;
    table.reference_temperature = renderer_desc->reference_temperature;
    if (!opal_ok(opal_particle_blackbody_color(&table, hottest, rgb), "opal_particle_blackbody_color"))
        return 0.0f;
    return FIRE_EMISSION_SCALE * rgb[0];
}

/* Is the eye deep inside a smoke particle (closer to its centre than half its radius)? */
static int eye_in_smoke(opal_particle_system smoke, const float eye[3])
{
    opal_particle_view view;
    uint32_t i;
    memset(&view, 0, sizeof(view));
    view.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_VIEW;
    view.header.size = sizeof(view);
    if (opal_particle_system_get_view(smoke, &view) != OPAL_OK)
        return 0;
    for (i = 0; i < view.count; ++i) {
        const float dx = view.position_x[i] - eye[0], dy = view.position_y[i] - eye[1];
        const float dz = view.position_z[i] - eye[2];
        if (dx * dx + dy * dy + dz * dz < 0.25f * view.radius[i] * view.radius[i])
            return 1;
    }
    return 0;
}

/* Is the ground seen through pixel p within 3 m (horizontally) of the box? The pixel's ray,
 * rotated to world space by the view matrix's transpose, meets the plane y = 0. */
static int ground_near_box(const opal_frame_desc* frame, const float eye[3], int p)
{
    const float focal = 1.0f / tanf(0.5f * FOV_Y), aspect = (float)WIDTH / (float)HEIGHT;
    const float* m = frame->view;
    const float d[3] = {(2.0f * ((float)(p % WIDTH) + 0.5f) / WIDTH - 1.0f) * aspect / focal,
                        (2.0f * ((float)(p / WIDTH) + 0.5f) / HEIGHT - 1.0f) / focal, -1.0f};
    float world[3], t, x, z, dx, dz;
    int i;
    for (i = 0; i < 3; ++i)
        world[i] = d[0] * m[i * 4 + 0] + d[1] * m[i * 4 + 1] + d[2] * m[i * 4 + 2];
    if (world[1] >= 0.0f)
        return 0;
    t = -eye[1] / world[1];
    x = eye[0] + t * world[0];
    z = eye[2] + t * world[2];
    dx = x < box_min[0] ? box_min[0] - x : x > box_max[0] ? x - box_max[0] : 0.0f;
    dz = z < box_min[2] ? box_min[2] - z : z > box_max[2] ? z - box_max[2] : 0.0f;
    return dx * dx + dz * dz < 9.0f;
}

static void measure(int frame_index, const opal_frame_desc* frame, const float eye[3], const float* base,
                    const float* final_rgba, const unsigned char* mask, int mask_ok, int inside, float hottest_emission,
                    Measures* m)
{
    long box = 0, box_changed = 0, hazed = 0;
    float frame_fire = 0.0f;
    int p, c;
    for (p = 0; p < WIDTH * HEIGHT; ++p) {
        const float* b = base + 4 * p;
        const float* f = final_rgba + 4 * p;
        double diff = 0.0;
        for (c = 0; c < 4; ++c)
            if (!isfinite(f[c]))
                ++m->non_finite;
        for (c = 0; c < 3; ++c)
            diff = fabs(f[c] - b[c]) > diff ? fabs(f[c] - b[c]) : diff;
        if (frame_index < 36 && f[0] > 1.0f && f[0] > f[1] && f[1] > f[2] && f[0] > b[0] + 0.5f) {
            ++m->warm_pixels;
            if (f[0] > m->brightest_fire)
                m->brightest_fire = f[0];
            if (f[0] > frame_fire)
                frame_fire = f[0];
        }
        if (b[3] == 2.0f) { /* the box (the engine's material id) */
            ++box;
            box_changed += diff > 0.02 * (b[0] + b[1] + b[2]) / 3.0;
        }
        if (mask_ok && b[3] == 1.0f && !mask[p] && ground_near_box(frame, eye, p)) {
            ++m->ground_clear_pixels;
            if (diff > m->ground_clear_diff)
                m->ground_clear_diff = diff;
        }
        hazed += diff > 0.01;
    }
    if (hottest_emission > 3.0f) { /* while the fire is hot (the first 0.55 s) */
        const double ratio = frame_fire / hottest_emission;
        if (m->fire_ratio_max == 0.0 || ratio < m->fire_ratio_min)
            m->fire_ratio_min = ratio;
        if (ratio > m->fire_ratio_max)
            m->fire_ratio_max = ratio;
    }
    if (box > 0 && (double)box_changed / (double)box > m->box_covered) {
        m->box_covered = (double)box_changed / (double)box;
        m->box_frame = frame_index;
    }
    if (inside) {
        const double fraction = (double)hazed / (double)(WIDTH * HEIGHT);
        if (m->inside_frames == 0 || fraction < m->inside_hazed)
            m->inside_hazed = fraction;
        ++m->inside_frames;
    }
}

/* Tone mapping for the PNG: exposure, 1 - exp(-x), then the sRGB curve. */
static unsigned char tone_map(float linear)
{
    double x = 1.0 - exp(-1.6 * (linear > 0.0f ? linear : 0.0f));
    x = x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055;
    return (unsigned char)(x * 255.0 + 0.5);
}

static void add_to_sheet(const float* rgba, int slot, unsigned char* sheet)
{
    const int ox = (slot % 2) * WIDTH, oy = (slot / 2) * HEIGHT;
    int x, y, c;
    for (y = 0; y < HEIGHT; ++y)
        for (x = 0; x < WIDTH; ++x) {
            /* texel row 0 is the bottom of the picture; the PNG's first row is its top */
            unsigned char* out = sheet + (((size_t)(oy + HEIGHT - 1 - y) * 2 * WIDTH) + ox + x) * 3;
            for (c = 0; c < 3; ++c)
                out[c] = tone_map(rgba[(y * WIDTH + x) * 4 + c]);
        }
}

int main(int argc, char** argv)
{
    const char* png = argc > 1 ? argv[1] : "particles_host_gl.png";
    App app;
    Scene scene;
    opal_particle_explosion_desc explosion;
    opal_particle_renderer_desc renderer_desc;
    opal_particle_system systems[OPAL_PARTICLE_EXPLOSION_LAYER_COUNT] = {NULL, NULL, NULL};
    opal_particle_renderer renderer = NULL;
    float* base = (float*)malloc(sizeof(float) * 4 * WIDTH * HEIGHT);
    float* final_rgba = (float*)malloc(sizeof(float) * 4 * WIDTH * HEIGHT);
    unsigned char* mask = (unsigned char*)malloc((size_t)WIDTH * HEIGHT);
    unsigned char* sheet = (unsigned char*)calloc((size_t)4 * WIDTH * HEIGHT, 3);
    Measures m;
    uint32_t drawn = 0;
    int ok, frame_index, layer, slot = 0, i;
    (void)create_targets; /* osmesa_engine.h's 8-bit targets and PNG dump are not used here */
    (void)write_png;
    memset(&app, 0, sizeof(app));
    memset(&scene, 0, sizeof(scene));
    memset(&m, 0, sizeof(m));
    ok = base && final_rgba && mask && sheet;
    for (i = 0; i + 2 < argc && i < SHEET_FRAMES; ++i) {
        sheet_frames[i] = atoi(argv[i + 2]);
        if (sheet_frames[i] < 0 || sheet_frames[i] >= FRAMES) {
            fprintf(stderr, EXAMPLE_NAME ": frame %s is not in 0..%d\n", argv[i + 2], FRAMES - 1);
            ok = 0;
        }
    }
    ok = ok && create_gl_context(&app) && create_hdr_targets(&app) && load_engine_gl(&scene.gl) &&
         make_scene(&scene) && attach_targets(&scene, &app);
    ok = ok && create_opal_gl(&app);

    /* Step 2: the preset at the origin, in metres (scale 1), with its default counts. */
    ok = ok && opal_ok(opal_particle_explosion_desc_defaults(&explosion), "opal_particle_explosion_desc_defaults");
    if (ok)
        explosion.seed = 7;
    ok = ok && opal_ok(opal_particle_explosion_create(app.context, &explosion, systems,
                                                      OPAL_PARTICLE_EXPLOSION_LAYER_COUNT),
                       "opal_particle_explosion_create");

    /* Step 3: an HDR fire table: luminance 1 at 2000 K, physical ratios between temperatures. */
    memset(&renderer_desc, 0, sizeof(renderer_desc));
    renderer_desc.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC;
    renderer_desc.header.size = sizeof(renderer_desc);
    renderer_desc.max_particles = 1024;
    renderer_desc.blackbody_scale = OPAL_PARTICLE_BLACKBODY_SCALE_RELATIVE_LUMINANCE;
    renderer_desc.min_temperature = 1000.0f;
    renderer_desc.max_temperature = 3500.0f;
    renderer_desc.reference_temperature = 2000.0f;
    ok = ok && opal_ok(opal_particle_renderer_create(app.backend, &renderer_desc, &renderer),
                       "opal_particle_renderer_create");

    /* Step 4: the frames. */
    for (frame_index = 0; ok && frame_index < FRAMES; ++frame_index) {
        opal_gl_frame_targets targets;
        opal_frame_desc frame;
        float eye[3], target[3];
        int mask_ok, inside;
        for (layer = 0; ok && layer < OPAL_PARTICLE_EXPLOSION_LAYER_COUNT; ++layer)
            ok = opal_ok(opal_particle_system_step(systems[layer], DT), "opal_particle_system_step");
        camera_at((float)(frame_index + 1) * DT, eye, target);
        ok = ok && describe_frame(&app, eye, target, &targets, &frame) && draw_scene(&scene, &frame) &&
             read_hdr(&app, base);
        /* dust, fire, smoke: each layer composited over what is there, smoke last */
        for (layer = 0; ok && layer < OPAL_PARTICLE_EXPLOSION_LAYER_COUNT; ++layer)
            ok = draw_layer(renderer, &frame, systems[layer], layer, &drawn);
        ok = ok && read_hdr(&app, final_rgba);
        if (!ok)
            break;
        mask_ok = mark_quads(&frame, systems, mask);
        inside = eye_in_smoke(systems[OPAL_PARTICLE_EXPLOSION_SMOKE], eye);
        measure(frame_index, &frame, eye, base, final_rgba, mask, mask_ok, inside,
                hottest_fire_emission(systems[OPAL_PARTICLE_EXPLOSION_FIRE], &renderer_desc), &m);
        for (i = 0; i < SHEET_FRAMES; ++i)
            if (sheet_frames[i] == frame_index)
                add_to_sheet(final_rgba, i, sheet), ++slot;
    }

    if (ok) {
        int passed = 1;
        printf("%d frames of %.4f s, %u particle draws in all\n", FRAMES, (double)DT, drawn);
        printf("non-finite channels: %ld (expected 0)\n", m.non_finite);
        passed &= m.non_finite == 0;
        printf("fireball (t < 1.2 s): %ld warm pixels (R > G > B, R > 1), brightest R = %.2f (expected >= 50, > 2)\n",
               m.warm_pixels, (double)m.brightest_fire);
        passed &= m.warm_pixels >= 50 && m.brightest_fire > 2.0f;
        printf("hot fire: brightest pixel R / hottest particle's emitted R in %.3f .. %.3f (expected in 0.4 .. 1)\n",
               m.fire_ratio_min, m.fire_ratio_max);
        passed &= m.fire_ratio_max > 0.0 && m.fire_ratio_min >= 0.4 && m.fire_ratio_max <= 1.0;
        printf("box pixels covered by particles: %.1f %% at frame %d (expected > 30 %%)\n", 100.0 * m.box_covered,
               m.box_frame);
        passed &= m.box_covered > 0.3;
        printf("ground pixels within 3 m of the box outside every billboard: %ld, largest change %.3g "
               "(expected > 1000, exactly 0)\n",
               m.ground_clear_pixels, m.ground_clear_diff);
        passed &= m.ground_clear_pixels > 1000 && m.ground_clear_diff == 0.0;
        printf("frames with the eye inside the smoke: %d, least hazed fraction %.1f %% "
               "(expected >= 1 frame, > 90 %%)\n",
               m.inside_frames, 100.0 * m.inside_hazed);
        passed &= m.inside_frames >= 1 && m.inside_hazed > 0.9;
        if (!passed)
            fprintf(stderr, EXAMPLE_NAME ": a check FAILED\n");
        ok = passed;
        if (slot == SHEET_FRAMES) {
            stbi_flip_vertically_on_write(0);
            if (stbi_write_png(png, 2 * WIDTH, 2 * HEIGHT, 3, sheet, 2 * WIDTH * 3))
                printf("wrote %s (frames %d, %d, %d, %d)\n", png, sheet_frames[0], sheet_frames[1], sheet_frames[2],
                       sheet_frames[3]);
            else
                ok = 0, fprintf(stderr, EXAMPLE_NAME ": could not write %s\n", png);
        }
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
    free(mask);
    free(sheet);
    return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
