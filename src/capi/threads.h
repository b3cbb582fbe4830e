// The worker-thread count of a call that takes one (0 = one per hardware thread).
#pragma once

#include <cstdint>
#include <thread>

namespace opal::capi {

inline uint32_t resolve_thread_count(uint32_t requested) {
    if (requested != 0) return requested;
    const unsigned hardware = std::thread::hardware_concurrency();
    return hardware != 0 ? hardware : 1;
}

}  // namespace opal::capi
