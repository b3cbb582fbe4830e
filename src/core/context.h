// The core context: allocator, logging and the live-object registry behind every opal_context.
#pragma once

#include "allocator.h"
#include "result.h"

#include <opal/opal.h>

#include <cstdint>

namespace opal::core {

class Context {
public:
    Context(const opal_context_desc& desc);

    Allocator& allocator() { return allocator_; }
    const Allocator& allocator() const { return allocator_; }

    // Delivers a message to the host's callback if its severity passes the threshold.
    void deliver(opal_log_severity severity, uint32_t id, const char* text) const;


private:
    Allocator allocator_;
    opal_log_callback log_callback_;
    void* log_user_data_;
    uint32_t log_min_severity_;
};

}  // namespace opal::core
