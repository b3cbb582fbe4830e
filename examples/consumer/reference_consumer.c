/* reference_consumer.c — a test program built against an installed Opal SDK's CPU reference
 * renderers (libopal_reference, opal/opal_particles_reference.h), as a conformance check on a
 * user's machine links them.
 *
 * It renders one particle with opal_particle_render_reference into a 3 x 3 image and checks
 * the centre pixel's alpha against the model's closed form (1 - e^(-2 tau r)), then makes one
 * rejected opal_particle_shade_rays call and checks that its message reaches libopal's last
 * error. It prints "OK" and exits 0 only if both hold.
 *
 * Build with CMake (CMakeLists.txt here: find_package(Opal) + Opal::reference) or with
 * pkg-config (build_with_pkgconfig.sh: cc reference_consumer.c $(pkg-config --cflags --libs
 * opal-reference)). */
#include <opal/opal_particles_reference.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

int main(void)
{
    opal_particle_optics_desc optics;
    opal_particle_reference_image_desc image;
    opal_particle_sphere_optics particle;
    opal_particle_ray ray;
    float rgba[3 * 3 * 4];
    const double expected = 1.0 - exp(-2.0 * 0.5 * 1.0); /* the centre ray of tau = 0.5, r = 1 */
    opal_result result;

    if (opal_particle_optics_desc_defaults(&optics) != OPAL_OK) {
        fprintf(stderr, "reference_consumer: opal_particle_optics_desc_defaults failed: %s\n",
                opal_get_last_error_message());
        return 1;
    }
    memset(&image, 0, sizeof(image));
    image.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_REFERENCE_IMAGE_DESC;
    image.header.size = (uint32_t)sizeof(image);
    image.width = 3;
    image.height = 3; /* an all-zero projection: the identity, an orthographic view */
    memset(&particle, 0, sizeof(particle));
    particle.center[2] = -5.0f;
    particle.radius = 1.0f;
    particle.density = 0.5f;

    result = opal_particle_render_reference(&optics, &image, &particle, 1, rgba, sizeof(rgba) / sizeof(rgba[0]));
    if (result != OPAL_OK) {
        fprintf(stderr, "reference_consumer: opal_particle_render_reference failed: %s (%d): %s\n",
                opal_result_string(result), (int)result, opal_get_last_error_message());
        return 1;
    }
    if (fabs(rgba[4 * 4 + 3] - expected) > 1e-5) {
        fprintf(stderr, "reference_consumer: centre alpha %g, expected %g\n", (double)rgba[4 * 4 + 3], expected);
        return 1;
    }

    memset(&ray, 0, sizeof(ray));
    ray.direction[2] = -1.0f;
    ray.scene_depth = INFINITY;
    result = opal_particle_shade_rays(&optics, &particle, 1, &ray, 1, NULL);
    if (result != OPAL_ERROR_INVALID_ARGUMENT || opal_get_last_message_id() != OPAL_MESSAGE_NULL_ARGUMENT ||
        strstr(opal_get_last_error_message(), "out_rgba") == NULL) {
        fprintf(stderr, "reference_consumer: a NULL out_rgba gave %d, message %u \"%s\"; expected INVALID_ARGUMENT, "
                        "NULL_ARGUMENT naming out_rgba\n",
                (int)result, (unsigned)opal_get_last_message_id(), opal_get_last_error_message());
        return 1;
    }
    printf("OK\n");
    return 0;
}
