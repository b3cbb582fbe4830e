#include "hosts/host.h"

namespace opal::hosts {

uint32_t Host::debug_message_count() const {
    std::lock_guard<std::mutex> lock(debug_mutex_);
    return debug_count_;
}

std::string Host::debug_messages() const {
    std::lock_guard<std::mutex> lock(debug_mutex_);
    return debug_text_;
}

void Host::clear_debug_messages() {
    std::lock_guard<std::mutex> lock(debug_mutex_);
    debug_count_ = 0;
    debug_text_.clear();
}

void Host::record_debug_message(const char* prefix, const char* text, size_t length) {
    std::lock_guard<std::mutex> lock(debug_mutex_);
    ++debug_count_;
    if (debug_text_.size() < 16384) {
        debug_text_ += prefix;
        debug_text_.append(text, length);
        debug_text_ += '\n';
    }
}

}  // namespace opal::hosts
