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

// Checks a render call's target chain inside an open frame scope: NULL (the scope's targets) or
// a struct byte-identical to the one opal_frame_begin was given.
core::Result check_scope_targets(const opal_backend_t& backend, const opal_frame_desc& frame, const char* function);

// Runs `record(view)` as one frame of `backend`, after the call has checked its own arguments
// and validated `frame_copy` / `view` (rhi::validate_frame_desc): refuses a backend already
// inside a call's frame (INVALID_STATE naming `function`). Outside a frame scope it begins the
// frame inside one HostCallScope, resolves the viewport, records, abandons the frame when
// anything failed (so nothing the host owns changes) and ends it: an implicit one-call frame.
// Inside an opal_frame_begin scope it records into the scope's open frame instead; a recording
// error there poisons the scope (opal_frame_end abandons it). Returns the first failure.
template <typename Record>
core::Result record_frame(opal_backend_t* backend, const opal_frame_desc& frame_copy, rhi::FrameView& view,
                          const char* function, Record&& record) {
    core::Context& context = backend->context->core;
    rhi::Device& device = *backend->device;
    if (backend->in_frame)
        return core::fail(&context, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_FRAME_SCOPE,
                          "%s called while this backend is already inside a frame", function);
    opal_frame_scope& scope = backend->scope;
    if (scope.open) {
        OPAL_TRY(check_scope_targets(*backend, frame_copy, function));
        if (scope.failure != OPAL_OK)
            return core::fail(&context, OPAL_ERROR_INVALID_STATE, OPAL_MESSAGE_FRAME_SCOPE,
                              "%s: an earlier call in this frame scope failed to record (%s); end the scope with "
                              "opal_frame_end",
                              function, opal_result_string(scope.failure));
        rhi::HostCallScope call(device);
        view.frame = scope.frame;
        backend->in_frame = true;
        core::Result result = rhi::resolve_viewport(context, frame_copy, &view);
        if (result == OPAL_OK) result = record(view);
        backend->in_frame = false;
        // A call that failed its checks recorded nothing; one whose commands failed did.
        const core::Result recorded = scope.frame.commands->status();
        if (recorded != OPAL_OK) scope.failure = recorded;
        return result;
    }
    rhi::HostCallScope call(device);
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
