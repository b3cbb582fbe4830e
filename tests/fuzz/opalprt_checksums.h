// Rewrites the CRC-32 fields of a (possibly mangled) .opalprt file so that they match its bytes:
// the header CRC, then every block's payload CRC as far as the block headers can be walked.
// Used by the fuzz target (so mutations reach the block decoders instead of stopping at the
// checksum) and by the unit tests that craft inconsistent files. Header-only, no Opal deps.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace opalprt_test {

inline uint32_t crc32(const uint8_t* p, size_t n) {
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; ++i) {
        c ^= p[i];
        for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    }
    return c ^ 0xFFFFFFFFu;
}

inline uint32_t read_u32(const uint8_t* p) {
    return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

inline void write_u32(uint8_t* p, uint32_t v) {
    for (int b = 0; b < 4; ++b) p[b] = uint8_t(v >> (8 * b));
}

inline void fix_checksums(std::vector<uint8_t>* file) {
    std::vector<uint8_t>& f = *file;
    if (f.size() < 64) return;
    write_u32(&f[60], crc32(f.data(), 60));
    size_t offset = 64;
    while (f.size() - offset >= 24) {
        const uint64_t size = uint64_t(read_u32(&f[offset + 8])) | uint64_t(read_u32(&f[offset + 12])) << 32;
        if (size > f.size() - offset - 24) return;
        write_u32(&f[offset + 16], crc32(&f[offset + 24], size_t(size)));
        offset += 24 + size_t(size);
    }
}

}  // namespace opalprt_test
