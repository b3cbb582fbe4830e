/* explosion_scene.h — the half of the ParticleFX tutorial that does not depend on the backend,
 * shared by particles_host_gl.c and particles_host_vulkan.c:
 *   - the engine's scene (a ground plane and an opaque box that stands inside the explosion) as
 *     a vertex list, and its lighting, which the engine's own shader and the particles share;
 *   - the camera's flight towards the explosion, climbing, and THROUGH the rising smoke column;
 *   - the explosion preset and one particle renderer (create_explosion), the fixed time step
 *     (step_explosion) and one layer's draw (draw_layer);
 *   - the checks on the frames (known answers; report() prints them and says whether all hold)
 *     and the tone-mapped 2 x 2 contact sheet.
 * An example defines EXAMPLE_NAME (and may define WIDTH and HEIGHT) before its first include.
 * Header-only (static functions) so each example stays one translation unit. */
#ifndef OPAL_EXAMPLES_EXPLOSION_SCENE_H
#define OPAL_EXAMPLES_EXPLOSION_SCENE_H

#include <opal/opal_particles.h>

#include "example_common.h" /* WIDTH, HEIGHT, opal_ok, stb, camera.h */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define DT (1.0f / 30.0f) /* the fixed time step: one simulation step per frame */
#define FRAMES 105        /* 3.5 seconds */
#define SHEET_FRAMES 4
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

/* ---- the engine's scene ---------------------------------------------------------------------- */

/* Vertex: position, normal, albedo, material id (the engine's shader writes it to alpha: 1
 * ground, 2 box; the checks find the box and the ground by it). */
#define VERTEX_FLOATS 10
#define SCENE_VERTICES ((1 + 5) * 6) /* the ground and the box's four sides and top, 6 each */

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

/* Writes the scene's SCENE_VERTICES vertices (a triangle list) to v. */
static void scene_vertices(float* v)
{
    const float ground_albedo[3] = {0.30f, 0.33f, 0.28f}, box_albedo[3] = {0.55f, 0.56f, 0.6f};
    const float g = 30.0f; /* the ground reaches 30 m in every direction */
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
        (void)put_quad(v, p010, p011, p111, p110, py, box_albedo, 2.0f);
    }
}

/* ---- the explosion ------------------------------------------------------------------------- */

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

/* The explosion preset at the origin, in metres (scale 1), with its default counts: three
 * particle systems (dust, fire, smoke) stepped on the CPU. Then one particle renderer with an
 * HDR fire table: luminance 1 at 2000 K, physical ratios between temperatures (cooling fire dims
 * as a black body does). The renderer's desc stays with the caller: the checks read its table. */
static int create_explosion(const App* app, opal_particle_system systems[OPAL_PARTICLE_EXPLOSION_LAYER_COUNT],
                            opal_particle_renderer_desc* renderer_desc, opal_particle_renderer* renderer)
{
    opal_particle_explosion_desc explosion;
    int ok = opal_ok(opal_particle_explosion_desc_defaults(&explosion), "opal_particle_explosion_desc_defaults");
    if (ok)
        explosion.seed = 7;
    ok = ok && opal_ok(opal_particle_explosion_create(app->context, &explosion, systems,
                                                      OPAL_PARTICLE_EXPLOSION_LAYER_COUNT),
                       "opal_particle_explosion_create");
    memset(renderer_desc, 0, sizeof(*renderer_desc));
    renderer_desc->header.type = OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC;
    renderer_desc->header.size = sizeof(*renderer_desc);
    renderer_desc->max_particles = 1024;
    renderer_desc->blackbody_scale = OPAL_PARTICLE_BLACKBODY_SCALE_RELATIVE_LUMINANCE;
    renderer_desc->min_temperature = 1000.0f;
    renderer_desc->max_temperature = 3500.0f;
    renderer_desc->reference_temperature = 2000.0f;
    return ok && opal_ok(opal_particle_renderer_create(app->backend, renderer_desc, renderer),
                         "opal_particle_renderer_create");
}

/* One simulation step of every layer. */
static int step_explosion(opal_particle_system systems[OPAL_PARTICLE_EXPLOSION_LAYER_COUNT])
{
    int layer;
    for (layer = 0; layer < OPAL_PARTICLE_EXPLOSION_LAYER_COUNT; ++layer)
        if (!opal_ok(opal_particle_system_step(systems[layer], DT), "opal_particle_system_step"))
            return 0;
    return 1;
}

/* One layer's draw with SPHERICAL billboards, which read the engine's depth so the box and the
 * ground cut the particles softly: always start from the defaults (fields appended later keep
 * their documented defaults), then the simulation's view fills the batch. The renderer copies
 * the batch during the call, so the simulation may step on at once. */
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
    int checked_frames;        /* frames measured */
    int sheet_panels;          /* contact-sheet panels filled */
} Measures;

/* What the checks need to know about a frame besides its pixels, taken from the simulation
 * when the frame is drawn (a host with frames in flight checks a frame later, after the
 * simulation has moved on). */
typedef struct FrameFacts {
    int frame;               /* 0 .. FRAMES - 1 */
    float view[16];          /* the frame's view matrix */
    float eye[3];
    unsigned char mask[WIDTH * HEIGHT]; /* 1 where a billboard quad may touch the pixel */
    int mask_ok;             /* 0: a quad reaches the near plane, any pixel may be touched */
    int inside;              /* the eye is deep inside a smoke particle */
    float hottest_emission;  /* the red channel the hottest fire particle emits */
} FrameFacts;

/* Marks the pixels each billboard quad may touch: SPHERICAL quads are squares of half size r
 * facing the camera at view depth d - r, d = -z of the centre (the quad is pulled towards the
 * eye). Returns 0 when a quad reaches the near plane (then every pixel may be touched). */
static int mark_quads(const float view_matrix[16], opal_particle_system* systems, unsigned char* mask)
{
    const float focal = 1.0f / tanf(0.5f * CAMERA_FOV_Y), aspect = (float)WIDTH / (float)HEIGHT;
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
            transform_point(view_matrix, p, c);
            depth = -c[2] - r;
            if (depth <= CAMERA_NEAR * 1.5f) {
                if (-c[2] + r > CAMERA_NEAR)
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

/* Takes the facts of frame `frame` from the simulation, as drawn with `desc` from `eye`. */
static void note_frame(int frame, const opal_frame_desc* desc, const float eye[3], opal_particle_system* systems,
                       const opal_particle_renderer_desc* renderer_desc, FrameFacts* facts)
{
    facts->frame = frame;
    memcpy(facts->view, desc->view, sizeof(facts->view));
    memcpy(facts->eye, eye, sizeof(facts->eye));
    facts->mask_ok = mark_quads(desc->view, systems, facts->mask);
    facts->inside = eye_in_smoke(systems[OPAL_PARTICLE_EXPLOSION_SMOKE], eye);
    facts->hottest_emission = hottest_fire_emission(systems[OPAL_PARTICLE_EXPLOSION_FIRE], renderer_desc);
}

/* Is the ground seen through pixel p within 3 m (horizontally) of the box? The pixel's ray,
 * rotated to world space by the view matrix's transpose, meets the plane y = 0. */
static int ground_near_box(const float view_matrix[16], const float eye[3], int p)
{
    const float focal = 1.0f / tanf(0.5f * CAMERA_FOV_Y), aspect = (float)WIDTH / (float)HEIGHT;
    const float* m = view_matrix;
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

/* Measures one frame: `base` is the engine's scene before the particles (RGBA float, alpha =
 * material id), `final_rgba` the frame with them; the frame goes on the contact sheet (2 * WIDTH
 * x 2 * HEIGHT RGB) when it is one of sheet_frames. */
static void measure(const FrameFacts* facts, const float* base, const float* final_rgba, Measures* m,
                    unsigned char* sheet)
{
    long box = 0, box_changed = 0, hazed = 0;
    float frame_fire = 0.0f;
    int p, c, i;
    for (p = 0; p < WIDTH * HEIGHT; ++p) {
        const float* b = base + 4 * p;
        const float* f = final_rgba + 4 * p;
        double diff = 0.0;
        for (c = 0; c < 4; ++c)
            if (!isfinite(f[c]))
                ++m->non_finite;
        for (c = 0; c < 3; ++c)
            diff = fabs(f[c] - b[c]) > diff ? fabs(f[c] - b[c]) : diff;
        if (facts->frame < 36 && f[0] > 1.0f && f[0] > f[1] && f[1] > f[2] && f[0] > b[0] + 0.5f) {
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
        if (facts->mask_ok && b[3] == 1.0f && !facts->mask[p] && ground_near_box(facts->view, facts->eye, p)) {
            ++m->ground_clear_pixels;
            if (diff > m->ground_clear_diff)
                m->ground_clear_diff = diff;
        }
        hazed += diff > 0.01;
    }
    if (facts->hottest_emission > 3.0f) { /* while the fire is hot (the first 0.55 s) */
        const double ratio = frame_fire / facts->hottest_emission;
        if (m->fire_ratio_max == 0.0 || ratio < m->fire_ratio_min)
            m->fire_ratio_min = ratio;
        if (ratio > m->fire_ratio_max)
            m->fire_ratio_max = ratio;
    }
    if (box > 0 && (double)box_changed / (double)box > m->box_covered) {
        m->box_covered = (double)box_changed / (double)box;
        m->box_frame = facts->frame;
    }
    if (facts->inside) {
        const double fraction = (double)hazed / (double)(WIDTH * HEIGHT);
        if (m->inside_frames == 0 || fraction < m->inside_hazed)
            m->inside_hazed = fraction;
        ++m->inside_frames;
    }
    ++m->checked_frames;
    for (i = 0; i < SHEET_FRAMES; ++i)
        if (sheet_frames[i] == facts->frame)
            add_to_sheet(final_rgba, i, sheet), ++m->sheet_panels;
}

/* argv[2..5] optionally choose the contact sheet's frames. */
static int parse_sheet_frames(int argc, char** argv)
{
    int i, ok = 1;
    for (i = 0; i + 2 < argc && i < SHEET_FRAMES; ++i) {
        sheet_frames[i] = atoi(argv[i + 2]);
        if (sheet_frames[i] < 0 || sheet_frames[i] >= FRAMES) {
            fprintf(stderr, EXAMPLE_NAME ": frame %s is not in 0..%d\n", argv[i + 2], FRAMES - 1);
            ok = 0;
        }
    }
    return ok;
}

/* Prints every check with what it expects; returns whether all hold. */
static int report(const Measures* m, uint32_t drawn)
{
    int passed = 1;
    printf("%d frames of %.4f s, %u particle draws in all\n", FRAMES, (double)DT, drawn);
    printf("frames checked: %d (expected %d)\n", m->checked_frames, FRAMES);
    passed &= m->checked_frames == FRAMES;
    printf("non-finite channels: %ld (expected 0)\n", m->non_finite);
    passed &= m->non_finite == 0;
    printf("fireball (t < 1.2 s): %ld warm pixels (R > G > B, R > 1), brightest R = %.2f (expected >= 50, > 2)\n",
           m->warm_pixels, (double)m->brightest_fire);
    passed &= m->warm_pixels >= 50 && m->brightest_fire > 2.0f;
    printf("hot fire: brightest pixel R / hottest particle's emitted R in %.3f .. %.3f (expected in 0.4 .. 1)\n",
           m->fire_ratio_min, m->fire_ratio_max);
    passed &= m->fire_ratio_max > 0.0 && m->fire_ratio_min >= 0.4 && m->fire_ratio_max <= 1.0;
    printf("box pixels covered by particles: %.1f %% at frame %d (expected > 30 %%)\n", 100.0 * m->box_covered,
           m->box_frame);
    passed &= m->box_covered > 0.3;
    printf("ground pixels within 3 m of the box outside every billboard: %ld, largest change %.3g "
           "(expected > 1000, exactly 0)\n",
           m->ground_clear_pixels, m->ground_clear_diff);
    passed &= m->ground_clear_pixels > 1000 && m->ground_clear_diff == 0.0;
    printf("frames with the eye inside the smoke: %d, least hazed fraction %.1f %% "
           "(expected >= 1 frame, > 90 %%)\n",
           m->inside_frames, 100.0 * m->inside_hazed);
    passed &= m->inside_frames >= 1 && m->inside_hazed > 0.9;
    if (!passed)
        fprintf(stderr, EXAMPLE_NAME ": a check FAILED\n");
    return passed;
}

/* Writes the contact sheet once all its panels are filled. */
static int write_sheet(const char* path, const unsigned char* sheet, const Measures* m)
{
    if (m->sheet_panels != SHEET_FRAMES)
        return 1;
    stbi_flip_vertically_on_write(0);
    if (!stbi_write_png(path, 2 * WIDTH, 2 * HEIGHT, 3, sheet, 2 * WIDTH * 3)) {
        fprintf(stderr, EXAMPLE_NAME ": could not write %s\n", path);
        return 0;
    }
    printf("wrote %s (frames %d, %d, %d, %d)\n", path, sheet_frames[0], sheet_frames[1], sheet_frames[2],
           sheet_frames[3]);
    return 1;
}

#endif /* OPAL_EXAMPLES_EXPLOSION_SCENE_H */
