// What every C ABI call of a module object that lives on a backend shares (opal_prt_lighting,
// opal_particle_renderer, the test scenes): drawing one call's work as a frame of the host's,
// and destroying the object inside a host call.
#pragma once

#include "capi/handles.h"
#include "core/allocator.h"
#include "core/context.h"
#include "core/result.h"
#include "rhi/frame_view.h"
#include "rhi/rhi.h"

namespace opal::capi {

// Runs `record(view)` as one frame of `backend`, after the call has checked its own arguments
// and validated `frame_copy` / `view` (rhi::validate_frame_desc): refuses a backend already
// inside a frame (INVALID_STATE naming `function`); then inside one HostCallScope begins the
// frame, resolves the viewport, records, abandons the frame when anything failed (so nothing
// the host owns changes) and ends it. Returns the first failure.
template <typename Record>
core::Result record_frame(opal_backend_t* backend, const opal_frame_desc& frame_copy, rhi::FrameView& view,
                          const char* function, Record&& record) {
    core::Context& context = backend->context->core;
    rhi::Device& device = *backend->device;
    if (backend->in_frame)
        return core::fail(&context, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_INVALID_VALUE,
                          "%s called while this backend is already inside a frame", function);
    rhi::HostCallScope scope(device);
    OPAL_TRY(device.begin_frame(frame_copy, &view.frame));
    backend->in_frame = true;
    core::Result result = rhi::resolve_viewport(context, frame_copy, &view);
    if (result == OPAL_OK) result = record(view);
    if (result != OPAL_OK) device.abandon_frame();
    const core::Result end = device.end_frame();
    backend->in_frame = false;
    return result != OPAL_OK ? result : end;
}

// Destroys a live, checked module object `object` (a struct with `backend` and an Owned `impl`,
// allocated through the context's allocator): its handle is unregistered, its GPU objects are
// released inside a host call (GL restores the host's state), and the backend counts one live
// object less.
template <typename Object>
void destroy_backend_object(Object* object) {
    unregister_handle(object);
    opal_backend_t* backend = object->backend;
    core::Context& context = backend->context->core;
    {
        rhi::HostCallScope scope(*backend->device);
        object->impl.reset();
    }
    core::OwnedDeleter deleter{&context.allocator(), sizeof(Object)};
    deleter(object);
}

}  // namespace opal::capi
