/* prt_scene.h — the half of the PrtLighting tutorial that does not depend on the backend, shared
 * by prt_host_gl.c and prt_host_vulkan.c:
 *   1. the engine's mesh: a sphere resting on a floor (made here; a real engine has its own);
 *   2. bake its per-vertex diffuse transfer on the CPU with shadows (opal_prt_bake_diffuse);
 *   3. store mesh + transfer in a PRT asset and save it as a .opalprt file (opal_prt_asset_*);
 *   4. at "load time", read the file back and create a lighting object from it that draws the
 *      ENGINE'S OWN vertex and index buffer (load_lighting: the buffer handle is a GL name or a
 *      VkBuffer, the only difference between the backends);
 *   5. the lighting: a sky hemisphere plus a sun disc, projected into spherical harmonics;
 * and the check on the picture: the floor is darker in the sphere's contact shadow than in the
 * open (the transfer really carries visibility).
 * An example defines EXAMPLE_NAME (and may define WIDTH and HEIGHT) before its first include.
 * Header-only (static functions) so each example stays one translation unit. */
#ifndef OPAL_EXAMPLES_PRT_SCENE_H
#define OPAL_EXAMPLES_PRT_SCENE_H

#include <opal/opal_prt.h>

#include "example_common.h" /* WIDTH, HEIGHT, opal_ok, stb, camera.h */

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ORDER 4
#define N (ORDER * ORDER)
#define RINGS 16
#define SEGMENTS 32
#define FLOOR_CELLS 24

/* The camera of every frame. */
static const float prt_eye[3] = {2.0f, 1.6f, 2.6f}, prt_target[3] = {0.0f, 0.35f, 0.0f};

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

/* The engine's mesh as it keeps it in its own GPU buffer: 24-byte vertices (position, normal),
 * then the 32-bit indices from *index_offset on; *size bytes in all (malloc'd; NULL on failure). */
static unsigned char* interleave_mesh(const Mesh* mesh, size_t* size, size_t* index_offset)
{
    const size_t vertex_bytes = (size_t)mesh->vertex_count * 24, index_bytes = (size_t)mesh->triangle_count * 12;
    unsigned char* bytes = (unsigned char*)malloc(vertex_bytes + index_bytes);
    uint32_t v;
    if (!bytes)
        return NULL;
    for (v = 0; v < mesh->vertex_count; ++v) {
        memcpy(bytes + (size_t)v * 24, mesh->positions + 3 * (size_t)v, 12);
        memcpy(bytes + (size_t)v * 24 + 12, mesh->normals + 3 * (size_t)v, 12);
    }
    memcpy(bytes + vertex_bytes, mesh->indices, index_bytes);
    *size = vertex_bytes + index_bytes;
    *index_offset = vertex_bytes;
    return bytes;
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

/* Step 4: load the file and create the GPU lighting object from it, drawing the engine's
 * buffer (interleave_mesh's layout): opal_prt_asset_lighting_desc gives the asset's desc, an
 * opal_prt_host_geometry chained into it names the engine's buffer, and
 * opal_prt_lighting_create uploads only the transfer and albedos
 * (opal_prt_lighting_create_from_asset would upload the asset's own copy of the mesh). The
 * asset is not needed afterwards. `buffer` is the GL buffer name or the VkBuffer as a uint64_t,
 * `buffer_size` its size in bytes (GL could pass 0 for "as GL reports"; Vulkan cannot query it). */
static int load_lighting(opal_context context, opal_backend backend, const char* path, uint64_t buffer,
                         uint64_t buffer_size, uint64_t index_offset, opal_prt_lighting* out)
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
        geometry.position_buffer_size = buffer_size;
        geometry.position_offset = 0;
        geometry.position_stride = 24; /* the normal that follows each position is the engine's business */
        geometry.index_type = OPAL_PRT_INDEX_TYPE_UINT32;
        geometry.index_buffer = buffer;
        geometry.index_buffer_size = buffer_size;
        geometry.index_offset = index_offset;
        geometry.index_count = desc.triangle_count * 3;
        desc.header.next = &geometry; /* desc.positions and desc.indices are now ignored */
        ok = opal_ok(opal_prt_lighting_create(backend, &desc, out), "opal_prt_lighting_create");
    }
    if (asset)
        opal_prt_asset_destroy(asset);
    return ok;
}

/* Step 5: the lighting, a sky hemisphere and (with `sun`) a sun disc, projected into SH on the
 * CPU. Lights add in SH. */
static int set_sky_and_sun(opal_prt_lighting lighting, int sun)
{
    const float up_axis[3] = {0.0f, 1.0f, 0.0f}, sky[3] = {0.35f, 0.45f, 0.7f}, ground[3] = {0.1f, 0.08f, 0.06f};
    const float sun_direction[3] = {-0.5f, 1.0f, -0.4f}, sun_radiance[3] = {9.0f, 8.0f, 6.5f};
    float light[3 * N], disc[3 * N];
    int i;
    if (!opal_ok(opal_sh_project_hemisphere(ORDER, up_axis, sky, ground, light, 3 * N), "opal_sh_project_hemisphere"))
        return 0;
    if (sun) {
        if (!opal_ok(opal_sh_project_cap(ORDER, sun_direction, 0.25f, sun_radiance, disc, 3 * N),
                     "opal_sh_project_cap"))
            return 0;
        for (i = 0; i < 3 * N; ++i)
            light[i] += disc[i];
    }
    return opal_ok(opal_prt_lighting_set_sh(lighting, ORDER, light, 3 * N), "opal_prt_lighting_set_sh");
}

/* The check: the mean brightness of the floor at (x, 0, z), found by projecting the point into
 * the frame's picture (RGBA8, texel row 0 = bottom = NDC y -1 on both backends); -1 outside. */
static double floor_brightness(const unsigned char* pixels, const opal_frame_desc* frame, float x, float z)
{
    const float p[3] = {x, 0.0f, z};
    float v[3], c[4];
    const unsigned char* texel;
    int i, px, py;
    transform_point(frame->view, p, v);
    for (i = 0; i < 4; ++i)
        c[i] = frame->projection[i] * v[0] + frame->projection[4 + i] * v[1] + frame->projection[8 + i] * v[2] +
               frame->projection[12 + i];
    px = (int)((c[0] / c[3] * 0.5f + 0.5f) * WIDTH);
    py = (int)((c[1] / c[3] * 0.5f + 0.5f) * HEIGHT);
    if (px < 0 || px >= WIDTH || py < 0 || py >= HEIGHT)
        return -1.0;
    texel = pixels + (py * WIDTH + px) * 4;
    return (texel[0] + texel[1] + texel[2]) / 3.0;
}

/* The floor in the contact shadow (just beside the sphere, away from the sun) must be darker
 * than 0.8 times the open floor. The brightnesses go to *shadow and *open when not NULL. */
static int check_shadow(const unsigned char* pixels, const opal_frame_desc* frame, double* shadow_out,
                        double* open_out)
{
    const double shadow = floor_brightness(pixels, frame, 0.55f, 0.45f); /* in front of the sphere */
    const double open = floor_brightness(pixels, frame, 1.1f, -0.9f);
    if (shadow_out)
        *shadow_out = shadow;
    if (open_out)
        *open_out = open;
    return shadow >= 0.0 && open > 0.0 && shadow < 0.8 * open;
}

#endif /* OPAL_EXAMPLES_PRT_SCENE_H */
