// The .opalprt asset (opal_prt.h, ".opalprt assets"): the data an asset owns, the checks shared
// by opal_prt_asset_create and the loader, and the file codec (container with CRC-checked
// blocks; mesh and transfer through Draco). No C ABI concerns here: failures come back as a
// Status plus a message, which the C API layer (src/capi/opal_prt_asset_api.cpp) reports. The
// fuzz target (tests/fuzz) drives decode() directly.
#pragma once

#include <opal/opal_prt.h>

#include <cstddef>
#include <cstdint>
#include <memory_resource>
#include <string>
#include <vector>

namespace opal::prt::asset {

template <typename T>
using Vector = std::pmr::vector<T>;

// Everything an asset holds, in one memory resource (the context's allocator).
struct Data {
    explicit Data(std::pmr::memory_resource* resource)
        : positions(resource), normals(resource), albedos(resource), indices(resource), transfer(resource),
          means(resource), bases(resource), cluster_ids(resource), weights(resource), grid_infos(resource),
          grid_offsets(resource), grid_vectors(resource) {}

    uint32_t vertex_count = 0;
    uint32_t triangle_count = 0;
    bool has_albedo = false;
    Vector<float> positions, normals, albedos;  // 3 per vertex (albedos empty when absent)
    Vector<uint32_t> indices;                   // 3 per triangle

    uint32_t order = 0, channels = 0, mode = 0, bounces = 0, flags = 0, sample_layout = 0;
    Vector<float> transfer;  // vertex_count * channels * order^2

    bool has_glossy = false;
    uint32_t light_order = 0, transferred_order = 0, glossy_channels = 0;
    float lobe_parameter = 0.0f;
    uint32_t glossy_flags = 0;
    uint32_t dimension = 0, cluster_count = 0, pca_count = 0;
    Vector<float> means, bases;
    Vector<uint32_t> cluster_ids;
    Vector<float> weights;

    Vector<opal_prt_probe_grid_info> grid_infos;
    Vector<uint64_t> grid_offsets;  // first float of grid g in grid_vectors
    Vector<float> grid_vectors;
};

// A failure message (printf-formatted, truncated at 511 characters) and its message id
// (opal_prt_message_id or opal_message_id; OPAL_MESSAGE_NONE when the failure has no more
// specific id than the caller's).
struct Message {
    char text[512] = {0};
    uint32_t id = OPAL_MESSAGE_NONE;
    void set(const char* format, ...)
#if defined(__GNUC__)
        __attribute__((format(printf, 2, 3)))
#endif
        ;
    // Sets id and text; returns false (for `return m->fail(...)` in a check).
    bool fail(uint32_t message_id, const char* format, ...)
#if defined(__GNUC__)
        __attribute__((format(printf, 3, 4)))
#endif
        ;
};

// Checks a desc's contents (not its header): the rules opal_prt_asset_create documents.
// `prefix` starts each message ("desc->" for create, "file: " for the loader). On failure
// returns false with *message set (its id names the failure: OPAL_MESSAGE_NULL_ARGUMENT for a
// NULL pointer).
bool validate(const opal_prt_asset_desc& desc, const char* prefix, Message* message);

// Copies a validated desc into *out (normals normalised). Throws std::bad_alloc.
void copy_from(const opal_prt_asset_desc& desc, Data* out);

// Views into `data`, keeping out->header's type and size. `glossy` and `grids` (room for
// data.grid_infos.size() views) are storage the caller keeps alive with the views.
void describe(const Data& data, opal_prt_glossy_view* glossy, opal_prt_probe_grid_view* grids,
              opal_prt_asset_desc* out);

struct SaveOptions {
    uint32_t position_bits = 0, normal_bits = 0, albedo_bits = 0, transfer_bits = 0;  // 0 = lossless
};

enum class Status { Ok, CorruptData, EncoderFailed };

// Writes the .opalprt file of `data` to *out (Draco blocks padded up to the loaders'
// OPAL_PRT_ASSET_MAX_EXPANSION). EncoderFailed: Draco refused. Throws std::bad_alloc.
Status encode(const Data& data, const SaveOptions& options, std::vector<uint8_t>* out, Message* message);

// The size of the fixed file header, and its checks (magic, version, header size and CRC, SH
// convention): a loader reads this much first and refuses a file that is not an asset before
// reading the rest. The message's id is OPAL_MESSAGE_PRT_ASSET_NOT_AN_ASSET (too short, wrong
// magic), OPAL_MESSAGE_PRT_ASSET_FORMAT_VERSION or OPAL_MESSAGE_PRT_ASSET_CORRUPT.
constexpr uint32_t kFileHeaderSize = 64;
Status check_header(const uint8_t* bytes, size_t size, Message* message);

// Decodes a .opalprt file into *out (a fresh Data). CorruptData with a message on any problem:
// check_header's ids for the header, OPAL_MESSAGE_PRT_ASSET_CORRUPT for the rest. Throws
// std::bad_alloc only when a justified allocation fails.
Status decode(const uint8_t* bytes, size_t size, Data* out, Message* message);

// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320), as zlib's crc32(0, bytes, size).
uint32_t crc32(const uint8_t* bytes, size_t size);

}  // namespace opal::prt::asset
