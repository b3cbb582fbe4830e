// C ABI: backends, frames and the integration test scenes.
#include "capi/backend_calls.h"
#include "capi/defaults.h"
#include "capi/guard.h"
#include "capi/handles.h"
#include "core/structs.h"
#include "diagnostics/test_scenes.h"
#include "rhi/frame_view.h"

#include <opal/opal.h>
#include <opal/opal_gl.h>
#include <opal/opal_vulkan.h>

#include <cstddef>
#include <cstring>

using namespace opal;

namespace {

// Wraps a freshly created device in a backend handle owned by `context`.
opal_result adopt_device(opal_context context, core::Owned<rhi::Device> device, opal_backend* out) {
    core::Context& core_context = context->core;
    return capi::create_handle(core_context.allocator(), &core_context, capi::kBackendHandle, context, out,
                               [&](opal_backend_t& backend) -> core::Result {
        backend.context = context;
        backend.device = std::move(device);
        core::log(&core_context, OPAL_LOG_SEVERITY_INFO, OPAL_MESSAGE_BACKEND_CREATED, "backend created: %s",
                  backend.device->info().device_name);
        return OPAL_OK;
    });
}

// Shared shape of every backend factory: checks, desc copy, device creation, adoption.
template <typename Desc, typename Create>
opal_result create_backend(opal_context context, const Desc* desc, opal_backend* out, uint32_t type,
                           Create&& create, size_t min_size = sizeof(Desc)) {
    OPAL_TRY(core::check_not_null(nullptr, out, "out"));
    *out = nullptr;
    OPAL_TRY(capi::check_context(context, "context"));
    const core::Context* ctx = &context->core;
    Desc copy;
    OPAL_TRY(core::read_struct(ctx, desc, type, min_size, "desc", &copy));
    const void* found = nullptr;
    OPAL_TRY(core::walk_chain(ctx, copy.header.next, "desc->header.next", nullptr, 0, &found));
    core::Owned<rhi::Device> device;
    OPAL_TRY(create(context->core, copy, &device));
    return adopt_device(context, std::move(device), out);
}

}  // namespace

extern "C" {

OPAL_DEFINE_DEFAULTS(opal_null_backend_desc_defaults, opal_null_backend_desc, OPAL_STRUCTURE_TYPE_NULL_BACKEND_DESC,
                     sizeof(opal_null_backend_desc), capi::NoDefaults())
OPAL_DEFINE_DEFAULTS(opal_gl_backend_desc_defaults, opal_gl_backend_desc, OPAL_STRUCTURE_TYPE_GL_BACKEND_DESC,
                     sizeof(opal_gl_backend_desc), capi::NoDefaults())
// Version 0.1 of the struct ended before frames_in_flight.
OPAL_DEFINE_DEFAULTS(opal_vulkan_backend_desc_defaults, opal_vulkan_backend_desc,
                     OPAL_STRUCTURE_TYPE_VULKAN_BACKEND_DESC, offsetof(opal_vulkan_backend_desc, frames_in_flight),
                     capi::NoDefaults())
OPAL_DEFINE_DEFAULTS(opal_frame_desc_defaults, opal_frame_desc, OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(opal_frame_desc),
                     [](opal_frame_desc& d) {
                         const core::Mat4 identity = core::mat4_identity();
                         std::memcpy(d.view, identity.m, sizeof(d.view));
                         std::memcpy(d.projection, identity.m, sizeof(d.projection));
                     })
OPAL_DEFINE_DEFAULTS(opal_test_scene_desc_defaults, opal_test_scene_desc, OPAL_STRUCTURE_TYPE_TEST_SCENE_DESC,
                     sizeof(opal_test_scene_desc), [](opal_test_scene_desc& d) { diagnostics::fill_scene_defaults(&d); })

OPAL_API opal_result opal_backend_create_null(opal_context context, const opal_null_backend_desc* desc,
                                              opal_backend* out) {
    return capi::guarded("opal_backend_create_null", [&]() -> opal_result {
        return create_backend(context, desc, out, OPAL_STRUCTURE_TYPE_NULL_BACKEND_DESC,
                              [](core::Context& ctx, const opal_null_backend_desc& copy, core::Owned<rhi::Device>* device) {
                                  if (copy.reserved[0] != 0 || copy.reserved[1] != 0)
                                      return core::fail(&ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO,
                                                        "desc->reserved must be 0");
                                  return backends::create_null_device(ctx, device);
                              });
    });
}

OPAL_API opal_result opal_backend_create_gl(opal_context context, const opal_gl_backend_desc* desc, opal_backend* out) {
    return capi::guarded("opal_backend_create_gl", [&]() -> opal_result {
        return create_backend(context, desc, out, OPAL_STRUCTURE_TYPE_GL_BACKEND_DESC,
                              [](core::Context& ctx, const opal_gl_backend_desc& copy, core::Owned<rhi::Device>* device) {
                                  OPAL_TRY(core::check_not_null(&ctx, reinterpret_cast<const void*>(copy.get_proc_address),
                                                                "desc->get_proc_address"));
                                  OPAL_TRY(core::check_bool(&ctx, copy.skip_state_restore, "desc->skip_state_restore"));
                                  if (copy.reserved != 0)
                                      return core::fail(&ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO,
                                                        "desc->reserved must be 0");
                                  return backends::create_gl_device(ctx, copy, device);
                              });
    });
}

OPAL_API opal_result opal_backend_create_vulkan(opal_context context, const opal_vulkan_backend_desc* desc,
                                                opal_backend* out) {
    return capi::guarded("opal_backend_create_vulkan", [&]() -> opal_result {
        return create_backend(
            context, desc, out, OPAL_STRUCTURE_TYPE_VULKAN_BACKEND_DESC,
            [](core::Context& ctx, const opal_vulkan_backend_desc& copy, core::Owned<rhi::Device>* device) {
                OPAL_TRY(core::check_not_null(&ctx, copy.instance, "desc->instance"));
                OPAL_TRY(core::check_not_null(&ctx, copy.physical_device, "desc->physical_device"));
                OPAL_TRY(core::check_not_null(&ctx, copy.device, "desc->device"));
                OPAL_TRY(core::check_not_null(&ctx, copy.queue, "desc->queue"));
                OPAL_TRY(core::check_not_null(&ctx, reinterpret_cast<const void*>(copy.get_instance_proc_addr),
                                              "desc->get_instance_proc_addr"));
                if (copy.frames_in_flight > 16)
                    return core::fail(&ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_FRAMES_IN_FLIGHT_RANGE,
                                      "desc->frames_in_flight is %u; it must be 0 (no pacing) to 16",
                                      copy.frames_in_flight);
                if (copy.reserved != 0)
                    return core::fail(&ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO,
                                      "desc->reserved must be 0");
                return backends::create_vulkan_device(ctx, copy, device);
            },
            // Version 0.1 of the struct ended before frames_in_flight.
            offsetof(opal_vulkan_backend_desc, frames_in_flight));
    });
}

OPAL_API opal_result opal_backend_destroy(opal_backend backend) {
    return capi::guarded("opal_backend_destroy", [&]() -> opal_result {
        OPAL_TRY(capi::check_backend(backend, "backend"));
        if (backend->scope.open)
            return core::fail(&backend->context->core, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_FRAME_SCOPE,
                              "opal_backend_destroy: a frame scope is open on this backend; call opal_frame_end first");
        char alive[256];
        if (capi::count_owned(backend, alive, sizeof(alive)) != 0)
            return core::fail(&backend->context->core, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_OBJECTS_STILL_ALIVE,
                              "objects created on this backend are still alive (%s); destroy them first", alive);
        capi::unregister_handle(backend);
        core::Context& context = backend->context->core;
        {
            rhi::HostCallScope scope(*backend->device);
            backend->test_scenes.reset();
        }
        core::OwnedDeleter deleter{&context.allocator(), sizeof(opal_backend_t)};
        deleter(backend);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_backend_get_info(opal_backend backend, opal_backend_info* info) {
    return capi::guarded("opal_backend_get_info", [&]() -> opal_result {
        OPAL_TRY(capi::check_backend(backend, "backend"));
        const core::Context* ctx = &backend->context->core;
        OPAL_TRY(core::check_output_struct(ctx, info, OPAL_STRUCTURE_TYPE_BACKEND_INFO, sizeof(opal_backend_info), "info"));
        const rhi::DeviceInfo& device = backend->device->info();
        info->backend_type = static_cast<uint32_t>(device.kind);
        info->api_version = device.api_version;
        std::memcpy(info->device_name, device.device_name, sizeof(info->device_name));
        info->device_name[sizeof(info->device_name) - 1] = '\0';
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_backend_get_memory_usage(opal_backend backend, opal_memory_usage* usage) {
    return capi::guarded("opal_backend_get_memory_usage", [&]() -> opal_result {
        OPAL_TRY(capi::check_backend(backend, "backend"));
        const core::Context* ctx = &backend->context->core;
        OPAL_TRY(core::check_output_struct(ctx, usage, OPAL_STRUCTURE_TYPE_MEMORY_USAGE, sizeof(opal_memory_usage),
                                           "usage"));
        const rhi::MemoryUsage memory = backend->device->memory_usage();
        usage->buffer_bytes = memory.buffer_bytes;
        usage->texture_bytes = memory.texture_bytes;
        usage->buffer_count = memory.buffer_count;
        usage->texture_count = memory.texture_count;
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_test_scene_render(opal_backend backend, const opal_frame_desc* frame,
                                            const opal_test_scene_desc* scene) {
    return capi::guarded("opal_test_scene_render", [&]() -> opal_result {
        OPAL_TRY(capi::check_backend(backend, "backend"));
        core::Context& context = backend->context->core;
        opal_test_scene_desc scene_copy;
        OPAL_TRY(core::read_struct(&context, scene, OPAL_STRUCTURE_TYPE_TEST_SCENE_DESC, sizeof(opal_test_scene_desc),
                                   "scene", &scene_copy));
        const void* found = nullptr;
        OPAL_TRY(core::walk_chain(&context, scene_copy.header.next, "scene->header.next", nullptr, 0, &found));
        diagnostics::SceneParameters parameters;
        OPAL_TRY(diagnostics::read_scene_parameters(context, scene_copy, &parameters));

        rhi::Device& device = *backend->device;
        opal_frame_desc frame_copy;
        rhi::FrameView view;
        OPAL_TRY(rhi::validate_frame_desc(context, device.kind(), frame, &frame_copy, &view));
        if (!backend->test_scenes && !backend->in_frame) {
            rhi::HostCallScope scope(device);
            backend->test_scenes = core::make_owned<diagnostics::TestScenes>(context.allocator(), context, device);
            if (!backend->test_scenes)
                return core::fail(&context, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                                  "out of host memory for the test scenes");
        }
        return capi::record_frame(backend, frame_copy, view, "opal_test_scene_render",
                                  [&](const rhi::FrameView& v) { return backend->test_scenes->render(v, parameters); });
    });
}

OPAL_API opal_result opal_frame_begin(opal_backend backend, const opal_frame_desc* frame) {
    return capi::guarded("opal_frame_begin", [&]() -> opal_result {
        OPAL_TRY(capi::check_backend(backend, "backend"));
        core::Context& context = backend->context->core;
        opal_frame_scope& scope = backend->scope;
        if (scope.open || backend->in_frame)
            return core::fail(&context, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_FRAME_SCOPE,
                              "opal_frame_begin: a frame scope is already open on this backend (opal_frame_end "
                              "first)");
        rhi::Device& device = *backend->device;
        opal_frame_desc frame_copy;
        rhi::FrameView view;
        OPAL_TRY(rhi::validate_frame_desc(context, device.kind(), frame, &frame_copy, &view));
        // The chained struct is kept to compare the calls' with (its own size, at most 256 bytes:
        // every target struct is far smaller).
        uint32_t size = 0;
        if (frame_copy.header.next) {
            const auto* header = static_cast<const opal_struct_header*>(frame_copy.header.next);
            size = header->size < sizeof(scope.targets) ? header->size : uint32_t(sizeof(scope.targets));
        }
        device.enter_host_call();
        const core::Result begun = device.begin_frame(frame_copy, &scope.frame);
        if (begun != OPAL_OK) {
            device.leave_host_call();
            return begun;
        }
        std::memcpy(scope.targets, frame_copy.header.next, size);
        scope.targets_size = size;
        scope.failure = OPAL_OK;
        scope.open = true;
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_frame_end(opal_backend backend) {
    return capi::guarded("opal_frame_end", [&]() -> opal_result {
        OPAL_TRY(capi::check_backend(backend, "backend"));
        opal_frame_scope& scope = backend->scope;
        if (!scope.open)
            return core::fail(&backend->context->core, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_FRAME_SCOPE,
                              "opal_frame_end: no frame scope is open on this backend (opal_frame_begin first)");
        rhi::Device& device = *backend->device;
        const core::Result failure = scope.failure;
        if (failure != OPAL_OK) device.abandon_frame();
        const core::Result end = device.end_frame();
        device.leave_host_call();
        scope = opal_frame_scope{};
        if (failure != OPAL_OK)
            return core::fail(&backend->context->core, failure, OPAL_MESSAGE_FRAME_SCOPE,
                              "opal_frame_end: a call in this frame scope failed to record (%s); the host's images "
                              "are back in layout_before",
                              opal_result_string(failure));
        return end;
    });
}

}  // extern "C"

namespace opal::capi {

core::Result check_scope_targets(const opal_backend_t& backend, const opal_frame_desc& frame, const char* function) {
    const opal_frame_scope& scope = backend.scope;
    const void* next = frame.header.next;
    if (!next) return OPAL_OK;
    const auto* header = static_cast<const opal_struct_header*>(next);
    if (header->size == scope.targets_size && std::memcmp(next, scope.targets, scope.targets_size) == 0)
        return OPAL_OK;
    return core::fail(&backend.context->core, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_FRAME_SCOPE,
                      "%s: inside a frame scope, frame->header.next must be NULL (the scope's targets) or the "
                      "target struct given to opal_frame_begin, unchanged",
                      function);
}

}  // namespace opal::capi
