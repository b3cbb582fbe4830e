/* consumer.c — the smallest program built against an installed Opal SDK.
 *
 * It performs the integration steps of opal.h on the null backend: version handshake, context,
 * backend, one test-scene frame, teardown. It prints "OK" and exits 0 only if every step
 * succeeded; on failure it prints the failing call, its result and Opal's message.
 *
 * Build with CMake (CMakeLists.txt here: find_package(Opal)) or with pkg-config
 * (build_with_pkgconfig.sh: cc consumer.c $(pkg-config --cflags --libs opal)). */
#include <opal/opal.h>

#include <stdio.h>

static int check(opal_result result, const char* call)
{
    if (result == OPAL_OK)
        return 1;
    fprintf(stderr, "consumer: %s failed: %s (%d): %s\n", call, opal_result_string(result), (int)result,
            opal_get_last_error_message());
    return 0;
}

int main(void)
{
    opal_context_desc context_desc;
    opal_null_backend_desc backend_desc;
    opal_frame_desc frame;
    opal_test_scene_desc scene;
    opal_context context = NULL;
    opal_backend backend = NULL;
    int ok = 1;

    if (opal_get_version() != OPAL_HEADER_VERSION) {
        fprintf(stderr, "consumer: runtime version %u.%u.%u differs from the headers' %u.%u.%u\n",
                (unsigned)OPAL_VERSION_GET_MAJOR(opal_get_version()), (unsigned)OPAL_VERSION_GET_MINOR(opal_get_version()),
                (unsigned)OPAL_VERSION_GET_PATCH(opal_get_version()), (unsigned)OPAL_VERSION_MAJOR,
                (unsigned)OPAL_VERSION_MINOR, (unsigned)OPAL_VERSION_PATCH);
        return 1;
    }

    if (!check(opal_context_desc_defaults(&context_desc), "opal_context_desc_defaults") ||
        !check(opal_context_create(&context_desc, &context), "opal_context_create"))
        return 1;

    ok = check(opal_null_backend_desc_defaults(&backend_desc), "opal_null_backend_desc_defaults") &&
         check(opal_backend_create_null(context, &backend_desc, &backend), "opal_backend_create_null") &&
         check(opal_frame_desc_defaults(&frame), "opal_frame_desc_defaults") &&
         check(opal_test_scene_desc_defaults(&scene), "opal_test_scene_desc_defaults") &&
         check(opal_test_scene_render(backend, &frame, &scene), "opal_test_scene_render");

    if (backend != NULL && !check(opal_backend_destroy(backend), "opal_backend_destroy"))
        ok = 0;
    if (!check(opal_context_destroy(context), "opal_context_destroy"))
        ok = 0;
    if (!ok)
        return 1;
    printf("OK\n");
    return 0;
}
