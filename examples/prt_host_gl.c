/* prt_host_gl.c — the PrtLighting tutorial: bake, save, load and render precomputed radiance
 * transfer in an OpenGL engine.
 *
 * The steps (the engine's own GL context and textures come from osmesa_engine.h, shared with
 * host_gl_osmesa.c):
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

#include <opal/opal_gl.h>
#include <opal/opal_prt.h>

#define ORDER 4
#define N (ORDER * ORDER)
#define RINGS 16
#define SEGMENTS 32
#define FLOOR_CELLS 24

/* Step 1: a unit-ish sphere (radius 0.5, centre (0, 0.5, 0)) on a 3 x 3 floor at y = 0. */
typedef struct Mesh {
    float* positions;
    float* normals;
    uint32_t* indices;
    uint32_t vertex_count, triangle_count;
} Mesh;

static void add_vertex(Mesh* m, float x, float y, float z, float nx, float ny, float nz)
{
    float* p = m->positions + 3 * m->vertex_count;
    float* n = m->normals + 3 * m->vertex_count;
    p[0] = x, p[1] = y, p[2] = z;
    n[0] = nx, n[1] = ny, n[2] = nz;
    ++m->vertex_count;
}

static void add_triangle(Mesh* m, uint32_t a, uint32_t b, uint32_t c)
{
    uint32_t* t = m->indices + 3 * m->triangle_count++;
    t[0] = a, t[1] = b, t[2] = c;
}

static int make_mesh(Mesh* m)
{
    const uint32_t sphere_vertices = (RINGS + 1) * (SEGMENTS + 1);
    const uint32_t floor_vertices = (FLOOR_CELLS + 1) * (FLOOR_CELLS + 1);
    const uint32_t triangles = 2 * RINGS * SEGMENTS + 2 * FLOOR_CELLS * FLOOR_CELLS;
    uint32_t r, s, base;
    const float pi = 3.14159265f;
    m->positions = (float*)malloc(sizeof(float) * 3 * (sphere_vertices + floor_vertices));
    m->normals = (float*)malloc(sizeof(float) * 3 * (sphere_vertices + floor_vertices));
    m->indices = (uint32_t*)malloc(sizeof(uint32_t) * 3 * triangles);
    if (!m->positions || !m->normals || !m->indices)
        return 0;
    for (r = 0; r <= RINGS; ++r)
        for (s = 0; s <= SEGMENTS; ++s) {
            const float theta = pi * (float)r / RINGS, phi = 2.0f * pi * (float)s / SEGMENTS;
            const float x = sinf(theta) * cosf(phi), y = cosf(theta), z = sinf(theta) * sinf(phi);
            add_vertex(m, 0.5f * x, 0.5f + 0.5f * y, 0.5f * z, x, y, z);
        }
    for (r = 0; r < RINGS; ++r)
        for (s = 0; s < SEGMENTS; ++s) {
            const uint32_t a = r * (SEGMENTS + 1) + s, b = a + SEGMENTS + 1;
            add_triangle(m, a, a + 1, b); /* counter-clockwise seen from outside */
            add_triangle(m, a + 1, b + 1, b);
        }
    base = m->vertex_count;
    for (r = 0; r <= FLOOR_CELLS; ++r)
        for (s = 0; s <= FLOOR_CELLS; ++s)
            add_vertex(m, -1.5f + 3.0f * (float)s / FLOOR_CELLS, 0.0f, -1.5f + 3.0f * (float)r / FLOOR_CELLS, 0, 1, 0);
    for (r = 0; r < FLOOR_CELLS; ++r)
        for (s = 0; s < FLOOR_CELLS; ++s) {
            const uint32_t a = base + r * (FLOOR_CELLS + 1) + s, c = a + FLOOR_CELLS + 1;
            add_triangle(m, a, c, a + 1); /* counter-clockwise seen from above */
            add_triangle(m, a + 1, c, c + 1);
        }
    return 1;
}

static void free_mesh(Mesh* m)
{
    free(m->positions);
    free(m->normals);
    free(m->indices);
}

/* Steps 2 and 3: bake shadowed transfer and save mesh + transfer as a .opalprt file. */
/* The engine's material: a terracotta sphere on a grey floor (linear RGB albedo per vertex). */
static float* make_albedos(const Mesh* mesh)
{
    float* albedos = (float*)malloc(sizeof(float) * 3 * mesh->vertex_count);
    uint32_t v;
    for (v = 0; albedos && v < mesh->vertex_count; ++v) {
        const int on_floor = mesh->positions[3 * v + 1] == 0.0f;
        albedos[3 * v + 0] = on_floor ? 0.7f : 0.9f;
        albedos[3 * v + 1] = on_floor ? 0.7f : 0.45f;
        albedos[3 * v + 2] = on_floor ? 0.7f : 0.3f;
    }
    return albedos;
}

static int bake_and_save(opal_context context, const Mesh* mesh, const char* path)
{
    opal_prt_bake_desc bake;
    opal_prt_asset_desc asset_desc;
    opal_prt_asset_save_desc save;
    opal_prt_asset asset = NULL;
    float* transfer = (float*)malloc(sizeof(float) * N * mesh->vertex_count);
    float* albedos = make_albedos(mesh);
    int ok;
    if (!transfer || !albedos) {
        free(transfer);
        free(albedos);
        return 0;
    }
    memset(&bake, 0, sizeof(bake));
    bake.header.type = OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC;
    bake.header.size = sizeof(bake);
    bake.positions = mesh->positions;
    bake.normals = mesh->normals;
    bake.indices = mesh->indices;
    bake.vertex_count = mesh->vertex_count;
    bake.triangle_count = mesh->triangle_count;
    bake.order = ORDER;
    bake.mode = OPAL_PRT_BAKE_MODE_SHADOWED;
    bake.rays_per_vertex = 256;
    bake.seed = 1;
    bake.channels = 1; /* one transfer vector per vertex, dotted with each colour of the light */
    ok = opal_ok(opal_prt_bake_diffuse(&bake, transfer, (uint64_t)N * mesh->vertex_count), "opal_prt_bake_diffuse");

    memset(&asset_desc, 0, sizeof(asset_desc));
    asset_desc.header.type = OPAL_STRUCTURE_TYPE_PRT_ASSET_DESC;
    asset_desc.header.size = sizeof(asset_desc);
    asset_desc.mesh.positions = mesh->positions;
    asset_desc.mesh.normals = mesh->normals;
    asset_desc.mesh.albedos = albedos; /* stored with the mesh; the transfer has them factored out */
    asset_desc.mesh.indices = mesh->indices;
    asset_desc.mesh.vertex_count = mesh->vertex_count;
    asset_desc.mesh.triangle_count = mesh->triangle_count;
    asset_desc.transfer.coefficients = transfer;
    asset_desc.transfer.order = ORDER;
    asset_desc.transfer.channels = 1;
    asset_desc.transfer.mode = OPAL_PRT_BAKE_MODE_SHADOWED;
    asset_desc.transfer.flags = OPAL_PRT_TRANSFER_ALBEDO_FACTORED;
    asset_desc.transfer.sample_layout = OPAL_PRT_SAMPLE_LAYOUT_PER_VERTEX;
    ok = ok && opal_ok(opal_prt_asset_create(context, &asset_desc, &asset), "opal_prt_asset_create");
    /* 12-bit quantised transfer, 16-bit positions, 12-bit normals (0 would be lossless). */
    memset(&save, 0, sizeof(save));
    save.header.type = OPAL_STRUCTURE_TYPE_PRT_ASSET_SAVE_DESC;
    save.header.size = sizeof(save);
    save.position_bits = 16;
    save.normal_bits = 12;
    save.albedo_bits = 8;
    save.transfer_bits = 12;
    ok = ok && opal_ok(opal_prt_asset_save_file(asset, &save, path), "opal_prt_asset_save_file");
    if (asset)
        opal_prt_asset_destroy(asset);
    free(transfer); /* the asset copied what it needed, and is gone now too */
    free(albedos);
    if (ok)
        printf("baked %u vertices at order %d and saved %s\n", mesh->vertex_count, ORDER, path);
    return ok;
}

/* Step 4a: the engine's mesh in its own GL buffer: 24-byte vertices (position, normal), then
 * the 32-bit indices. A real engine already has this buffer. */
static int upload_engine_mesh(const Mesh* mesh, GLuint* buffer, size_t* index_offset)
{
    PFNGLCREATEBUFFERSPROC CreateBuffers = (PFNGLCREATEBUFFERSPROC)OSMesaGetProcAddress("glCreateBuffers");
    PFNGLNAMEDBUFFERSTORAGEPROC BufferStorage = (PFNGLNAMEDBUFFERSTORAGEPROC)OSMesaGetProcAddress("glNamedBufferStorage");
    const size_t vertex_bytes = (size_t)mesh->vertex_count * 24, index_bytes = (size_t)mesh->triangle_count * 12;
    unsigned char* bytes = (unsigned char*)malloc(vertex_bytes + index_bytes);
    uint32_t v;
    if (!bytes || !CreateBuffers || !BufferStorage) {
        free(bytes);
        return 0;
    }
    for (v = 0; v < mesh->vertex_count; ++v) {
        memcpy(bytes + (size_t)v * 24, mesh->positions + 3 * (size_t)v, 12);
        memcpy(bytes + (size_t)v * 24 + 12, mesh->normals + 3 * (size_t)v, 12);
    }
    memcpy(bytes + vertex_bytes, mesh->indices, index_bytes);
    CreateBuffers(1, buffer);
    BufferStorage(*buffer, (GLsizeiptr)(vertex_bytes + index_bytes), bytes, 0);
    free(bytes);
    *index_offset = vertex_bytes;
    return gl_ok("creating the engine's mesh buffer");
}

/* Step 4b: load the file and create the GPU lighting object from it, drawing the engine's
 * buffer; the asset is not needed afterwards (Opal copies the transfer and albedos). */
static int load_lighting(opal_context context, opal_backend backend, const char* path, GLuint buffer,
                         size_t index_offset, opal_prt_lighting* out)
{
    opal_prt_asset asset = NULL;
    opal_prt_lighting_desc desc;
    opal_prt_host_geometry geometry;
    int ok = opal_ok(opal_prt_asset_load_file(context, path, &asset), "opal_prt_asset_load_file") &&
             opal_ok(opal_prt_asset_lighting_desc(asset, NULL, &desc), "opal_prt_asset_lighting_desc");
    if (ok) {
        memset(&geometry, 0, sizeof(geometry));
        geometry.header.type = OPAL_STRUCTURE_TYPE_PRT_HOST_GEOMETRY;
        geometry.header.size = sizeof(geometry);
        geometry.position_buffer = buffer;
        geometry.position_offset = 0;
        geometry.position_stride = 24; /* the normal that follows each position is the engine's business */
        geometry.index_type = OPAL_PRT_INDEX_TYPE_UINT32;
        geometry.index_buffer = buffer;
        geometry.index_offset = index_offset;
        geometry.index_count = desc.triangle_count * 3;
        desc.header.next = &geometry; /* desc.positions and desc.indices are now ignored */
        ok = opal_ok(opal_prt_lighting_create(backend, &desc, out), "opal_prt_lighting_create");
    }
    if (asset)
        opal_prt_asset_destroy(asset);
    return ok;
}

/* Step 5: lighting and one frame. */
static int render_frame(App* app, opal_prt_lighting lighting)
{
    const float up_axis[3] = {0.0f, 1.0f, 0.0f}, sky[3] = {0.35f, 0.45f, 0.7f}, ground[3] = {0.1f, 0.08f, 0.06f};
    const float sun_direction[3] = {-0.5f, 1.0f, -0.4f}, sun_radiance[3] = {9.0f, 8.0f, 6.5f};
    const float eye[3] = {2.0f, 1.6f, 2.6f}, target[3] = {0.0f, 0.35f, 0.0f};
    const float background[4] = {0.05f, 0.06f, 0.08f, 1.0f};
    float light[3 * N], sun[3 * N];
    opal_gl_frame_targets targets;
    opal_frame_desc frame;
    opal_prt_render_desc draw;
    int i;
    if (!opal_ok(opal_sh_project_hemisphere(ORDER, up_axis, sky, ground, light, 3 * N), "opal_sh_project_hemisphere") ||
        !opal_ok(opal_sh_project_cap(ORDER, sun_direction, 0.25f, sun_radiance, sun, 3 * N), "opal_sh_project_cap"))
        return 0;
    for (i = 0; i < 3 * N; ++i)
        light[i] += sun[i]; /* lights add in SH */
    if (!opal_ok(opal_prt_lighting_set_sh(lighting, ORDER, light, 3 * N), "opal_prt_lighting_set_sh"))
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

    if (!describe_frame(app, eye, target, &targets, &frame))
        return 0;
    if (!opal_ok(opal_prt_render_desc_defaults(&draw), "opal_prt_render_desc_defaults"))
        return 0;
    draw.exposure = 1.0f; /* a linear scale into the 8-bit target; tone mapping is the engine's */
    return opal_ok(opal_prt_lighting_render(lighting, &frame, &draw), "opal_prt_lighting_render");
}

/* The check: mean brightness of the floor in the contact shadow (just beside the sphere, away
 * from the sun) against the open floor, both found by projecting floor points into the image. */
static double floor_brightness(const unsigned char* pixels, float x, float z)
{
    const float eye[3] = {2.0f, 1.6f, 2.6f}, target[3] = {0.0f, 0.35f, 0.0f}, up[3] = {0.0f, 1.0f, 0.0f};
    float view[16], projection[16], p[4] = {0, 0, 0, 1}, v[4], c[4];
    int i, k, px, py;
    look_at(eye, target, up, view);
    perspective_gl(0.8f, (float)WIDTH / (float)HEIGHT, 0.1f, 50.0f, projection);
    p[0] = x, p[2] = z;
    for (i = 0; i < 4; ++i)
        for (v[i] = 0, k = 0; k < 4; ++k)
            v[i] += view[k * 4 + i] * p[k];
    for (i = 0; i < 4; ++i)
        for (c[i] = 0, k = 0; k < 4; ++k)
            c[i] += projection[k * 4 + i] * v[k];
    px = (int)((c[0] / c[3] * 0.5f + 0.5f) * WIDTH);
    py = (int)((c[1] / c[3] * 0.5f + 0.5f) * HEIGHT); /* GL row 0 = bottom = NDC y -1 */
    if (px < 0 || px >= WIDTH || py < 0 || py >= HEIGHT)
        return -1.0;
    return (pixels[(py * WIDTH + px) * 4] + pixels[(py * WIDTH + px) * 4 + 1] + pixels[(py * WIDTH + px) * 4 + 2]) / 3.0;
}

static int check_shadow(App* app)
{
    unsigned char* pixels = (unsigned char*)malloc((size_t)WIDTH * HEIGHT * 4);
    double shadow, open;
    int ok;
    if (!pixels)
        return 0;
    app->GetTextureImage(app->color_texture, 0, GL_RGBA, GL_UNSIGNED_BYTE, WIDTH * HEIGHT * 4, pixels);
    shadow = floor_brightness(pixels, 0.55f, 0.45f); /* in front of the sphere, away from the sun */
    open = floor_brightness(pixels, 1.1f, -0.9f);
    free(pixels);
    ok = gl_ok("glGetTextureImage") && shadow >= 0.0 && open > 0.0 && shadow < 0.8 * open;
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
    GLuint engine_buffer = 0;
    size_t index_offset = 0;
    int ok;
    memset(&app, 0, sizeof(app));
    memset(&mesh, 0, sizeof(mesh));
    ok = create_gl_context(&app) && create_targets(&app) && make_mesh(&mesh);
    ok = ok && create_opal_gl(&app);
    ok = ok && bake_and_save(app.context, &mesh, asset_path);
    ok = ok && upload_engine_mesh(&mesh, &engine_buffer, &index_offset);
    ok = ok && load_lighting(app.context, app.backend, asset_path, engine_buffer, index_offset, &lighting);
    ok = ok && render_frame(&app, lighting) && check_shadow(&app) && write_png(&app, png);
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
