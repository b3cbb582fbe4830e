// Transient textures of a module's passes (reduced-resolution layers, scene copies, heat
// targets), recycled by purpose, type, format, extent and usage instead of recreated when a
// host changes sizes or resolution divisors from frame to frame.
//
// An entry is created on first use and returned again for every later request with the same
// key, so after warm-up a host that cycles through a few sizes allocates nothing. Entries
// beyond `capacity`, or not requested in the last `max_idle` requests, are dropped, least
// recently used first; pinned entries (a target whose contents a later call still needs) are
// never dropped. Dropping goes through the device's normal destruction, which on Vulkan waits
// in the release queue until no recorded frame can still use the texture (opal_vulkan.h), so a
// texture the previous frame still samples is never destroyed under it.
#pragma once

#include "rhi/rhi.h"

namespace opal::rhi {

class TexturePool {
public:
    TexturePool(core::Context& context, Device& device, uint32_t capacity = 12, uint32_t max_idle = 256);

    // The pool's texture for (purpose, desc): same purpose, type, format, width, height, depth,
    // mip count and usage. `purpose` separates textures of equal shape that hold different
    // data at once (a module's own small enum). desc.debug_name names a new texture.
    Result get(uint32_t purpose, const TextureDesc& desc, Texture** out);
    // A pinned texture is never dropped (until unpinned or clear()).
    void set_pinned(const Texture* texture, bool pinned);
    // Drops every entry (deferred on Vulkan like any destruction).
    void clear();

    uint32_t size() const { return uint32_t(entries_.size()); }
    // Textures created since the pool was made (for tests: recycling means this stops growing).
    uint64_t created() const { return created_; }

private:
    struct Entry {
        uint32_t purpose = 0;
        TextureDesc desc;
        Owned<Texture> texture;
        uint64_t last_use = 0;
        bool pinned = false;
    };
    static constexpr uint64_t kRecent = 4;
    static bool same_shape(const TextureDesc& a, const TextureDesc& b);
    void trim();

    core::Context& context_;
    Device& device_;
    core::Vector<Entry> entries_;
    uint32_t capacity_;
    uint32_t max_idle_;
    uint64_t clock_ = 0;
    uint64_t created_ = 0;
};

}  // namespace opal::rhi
