#include "context.h"

namespace opal::core {

Context::Context(const opal_context_desc& desc)
    : allocator_(desc.allocate, desc.free, desc.allocator_user_data),
      log_callback_(desc.log_callback),
      log_user_data_(desc.log_user_data),
      log_min_severity_(desc.log_min_severity) {}

void Context::deliver(opal_log_severity severity, uint32_t id, const char* text) const {
    if (log_callback_ && static_cast<uint32_t>(severity) >= log_min_severity_) {
        log_callback_(severity, id, text, log_user_data_);
    }
}

}  // namespace opal::core
