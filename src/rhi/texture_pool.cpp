#include "rhi/texture_pool.h"

#include "core/context.h"

namespace opal::rhi {

TexturePool::TexturePool(core::Context& context, Device& device, uint32_t capacity, uint32_t max_idle)
    : context_(context), device_(device), entries_(&context.allocator()), capacity_(capacity), max_idle_(max_idle) {}

bool TexturePool::same_shape(const TextureDesc& a, const TextureDesc& b) {
    return a.type == b.type && a.format == b.format && a.width == b.width && a.height == b.height &&
           a.depth == b.depth && a.mip_levels == b.mip_levels && a.usage == b.usage;
}

Result TexturePool::get(uint32_t purpose, const TextureDesc& desc, Texture** out) {
    *out = nullptr;
    ++clock_;
    for (Entry& entry : entries_)
        if (entry.purpose == purpose && same_shape(entry.desc, desc)) {
            entry.last_use = clock_;
            *out = entry.texture.get();
            trim();
            return OPAL_OK;
        }
    Entry entry;
    entry.purpose = purpose;
    entry.desc = desc;
    entry.desc.debug_name = nullptr;  // the caller's string need not outlive the call
    entry.last_use = clock_;
    OPAL_TRY(device_.create_texture(desc, nullptr, &entry.texture));
    ++created_;
    entries_.push_back(std::move(entry));
    *out = entries_.back().texture.get();
    trim();
    return OPAL_OK;
}

void TexturePool::set_pinned(const Texture* texture, bool pinned) {
    for (Entry& entry : entries_)
        if (entry.texture.get() == texture) entry.pinned = pinned;
}

void TexturePool::trim() {
    // Drop idle entries, then the least recently used beyond capacity; never a pinned entry nor
    // one of the last kRecent requests (one module call asks for a few textures in a row and
    // uses them all).
    for (;;) {
        size_t victim = entries_.size();
        uint64_t oldest = clock_;
        for (size_t i = 0; i < entries_.size(); ++i) {
            const Entry& entry = entries_[i];
            if (entry.pinned || clock_ - entry.last_use < kRecent) continue;
            if (entry.last_use < oldest) {
                oldest = entry.last_use;
                victim = i;
            }
        }
        if (victim == entries_.size()) return;
        const bool idle = clock_ - oldest > max_idle_;
        if (!idle && entries_.size() <= capacity_) return;
        entries_.erase(entries_.begin() + std::ptrdiff_t(victim));
    }
}

void TexturePool::clear() { entries_.clear(); }

}  // namespace opal::rhi
