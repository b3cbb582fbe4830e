// C ABI of .opalprt assets (opal_prt.h, ".opalprt assets"): handles owned by a context, argument
// checks, file IO; the contents and the codec live in prt/asset.
#include "capi/guard.h"
#include "capi/handles.h"
#include "core/structs.h"
#include "prt/asset/asset.h"

#include <opal/opal_prt.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include <sys/stat.h>

using namespace opal;
namespace asset = opal::prt::asset;

struct opal_prt_asset_t {
    explicit opal_prt_asset_t(opal_context_t* owner)
        : context(owner), data(&owner->core.allocator()), grid_views(&owner->core.allocator()),
          encoded(&owner->core.allocator()) {}
    opal_context_t* context;
    asset::Data data;
    opal_prt_glossy_view glossy_view{};
    asset::Vector<opal_prt_probe_grid_view> grid_views;
    // The last encoding (size query then write encode once); guarded by `mutex`.
    std::mutex mutex;
    bool encoded_valid = false;
    asset::SaveOptions encoded_options;
    asset::Vector<uint8_t> encoded;
};

namespace {

const capi::HandleKind kAssetHandle = {"opal_prt_asset", "opal_prt_asset_create or opal_prt_asset_load_*"};

core::Result check_asset(opal_prt_asset a, const char* argument) {
    return capi::check_handle(a, kAssetHandle, argument);
}

void delete_asset(opal_prt_asset_t* a) {
    core::OwnedDeleter{&a->context->core.allocator(), sizeof(opal_prt_asset_t)}(a);
}

// A new asset filled by `fill(opal_prt_asset_t*)` (OPAL_OK or an error), with its views built,
// registered in *out; on error or exception nothing is left allocated.
template <typename Fill>
opal_result make_asset(opal_context context, opal_prt_asset* out, Fill&& fill) {
    return capi::create_handle(context->core.allocator(), &context->core, kAssetHandle, context, out,
                               [&](opal_prt_asset_t& a) -> core::Result {
        OPAL_TRY(fill(&a));
        a.grid_views.resize(a.data.grid_infos.size());
        opal_prt_asset_desc ignored{};
        asset::describe(a.data, &a.glossy_view, a.grid_views.data(), &ignored);
        return OPAL_OK;
    }, context);
}

core::Result read_save_options(const opal_prt_asset_save_desc* desc, asset::SaveOptions* options) {
    *options = asset::SaveOptions{};
    if (!desc) return OPAL_OK;
    opal_prt_asset_save_desc d;
    OPAL_TRY(core::read_struct(nullptr, desc, OPAL_STRUCTURE_TYPE_PRT_ASSET_SAVE_DESC,
                               sizeof(opal_prt_asset_save_desc), "desc", &d));
    OPAL_TRY(core::walk_chain(nullptr, d.header.next, "desc->header.next", nullptr, 0, nullptr));
    const struct {
        uint32_t bits;
        const char* name;
    } fields[] = {{d.position_bits, "desc->position_bits"},
                  {d.normal_bits, "desc->normal_bits"},
                  {d.albedo_bits, "desc->albedo_bits"},
                  {d.transfer_bits, "desc->transfer_bits"}};
    for (const auto& f : fields)
        if (f.bits != 0 && (f.bits < 4 || f.bits > 30))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_ASSET_QUANTISATION_BITS,
                              "%s is %u; it must be 0 (lossless) or 4..30 quantisation bits", f.name, f.bits);
    options->position_bits = d.position_bits;
    options->normal_bits = d.normal_bits;
    options->albedo_bits = d.albedo_bits;
    options->transfer_bits = d.transfer_bits;
    return OPAL_OK;
}

bool same(const asset::SaveOptions& a, const asset::SaveOptions& b) {
    return a.position_bits == b.position_bits && a.normal_bits == b.normal_bits && a.albedo_bits == b.albedo_bits &&
           a.transfer_bits == b.transfer_bits;
}

// Encodes into a->encoded unless the cache already holds this encoding. Call with a->mutex held.
core::Result encode_cached(opal_prt_asset_t* a, const asset::SaveOptions& options, const char* function) {
    if (a->encoded_valid && same(a->encoded_options, options)) return OPAL_OK;
    a->encoded_valid = false;
    std::vector<uint8_t> bytes;
    asset::Message message;
    switch (asset::encode(a->data, options, &bytes, &message)) {
        case asset::Status::Ok: break;
        default:
            return core::fail(&a->context->core, OPAL_ERROR_BACKEND_ERROR, OPAL_MESSAGE_BACKEND_CALL_FAILED, "%s: %s",
                              function, message.text);
    }
    a->encoded.assign(bytes.begin(), bytes.end());
    a->encoded_options = options;
    a->encoded_valid = true;
    return OPAL_OK;
}

// Reads the file at `path` into *bytes: its fixed header first, refused (CORRUPT_DATA) before
// anything else is read when it is not an asset's; then exactly the file's size, in one
// allocation. Directories and unreadable files are IO errors.
core::Result read_asset_file(opal_context context, const char* path, std::vector<uint8_t>* bytes) {
    const core::Context* ctx = &context->core;
    const char* function = "opal_prt_asset_load_file";
    std::FILE* file = std::fopen(path, "rb");
    if (!file)
        return core::fail(ctx, OPAL_ERROR_IO, OPAL_MESSAGE_IO_FAILED, "%s: cannot open \"%s\": %s", function, path,
                          std::strerror(errno));
    struct Closer {
        std::FILE* file;
        ~Closer() { std::fclose(file); }
    } closer{file};
    struct stat info = {};
    if (fstat(fileno(file), &info) != 0)
        return core::fail(ctx, OPAL_ERROR_IO, OPAL_MESSAGE_IO_FAILED, "%s: cannot inspect \"%s\": %s", function, path,
                          std::strerror(errno));
    if (!S_ISREG(info.st_mode))
        return core::fail(ctx, OPAL_ERROR_IO, OPAL_MESSAGE_IO_FAILED, "%s: \"%s\" is %s, not a regular file", function,
                          path, S_ISDIR(info.st_mode) ? "a directory" : "a device, pipe or socket");
    const uint64_t file_size = uint64_t(info.st_size);
    uint8_t header[asset::kFileHeaderSize];
    const size_t header_bytes = std::fread(header, 1, sizeof(header), file);
    if (header_bytes < sizeof(header) && std::ferror(file))
        return core::fail(ctx, OPAL_ERROR_IO, OPAL_MESSAGE_IO_FAILED, "%s: cannot read \"%s\": %s", function, path,
                          std::strerror(errno));
    asset::Message message;
    if (asset::check_header(header, header_bytes, &message) != asset::Status::Ok)
        return core::fail(ctx, OPAL_ERROR_CORRUPT_DATA, message.id, "%s(\"%s\"): %s", function, path,
                          message.text);
    if (file_size > uint64_t(SIZE_MAX) || file_size < sizeof(header))
        return core::fail(ctx, OPAL_ERROR_CORRUPT_DATA, OPAL_MESSAGE_PRT_ASSET_TOO_LARGE,
                          "%s(\"%s\"): the file's size of %llu bytes cannot be read into this process", function, path,
                          (unsigned long long)file_size);
    bytes->resize(size_t(file_size));
    std::memcpy(bytes->data(), header, sizeof(header));
    const size_t rest = size_t(file_size) - sizeof(header);
    const size_t got = rest ? std::fread(bytes->data() + sizeof(header), 1, rest, file) : 0;
    if (got != rest) {
        const bool failed = std::ferror(file) != 0;
        return core::fail(ctx, OPAL_ERROR_IO, OPAL_MESSAGE_IO_FAILED, "%s: cannot read \"%s\": %s", function, path,
                          failed ? std::strerror(errno) : "the file shrank while it was read");
    }
    return OPAL_OK;
}

core::Result decode_into(opal_context context, const uint8_t* bytes, size_t size, opal_prt_asset_t* a,
                         const char* what) {
    asset::Message message;
    if (asset::decode(bytes, size, &a->data, &message) != asset::Status::Ok)
        return core::fail(&context->core, OPAL_ERROR_CORRUPT_DATA, message.id, "%s: %s", what,
                          message.text);
    return OPAL_OK;
}

}  // namespace

extern "C" {

OPAL_API opal_result opal_prt_asset_create(opal_context context, const opal_prt_asset_desc* desc,
                                           opal_prt_asset* out) {
    return capi::guarded("opal_prt_asset_create", [&]() -> opal_result {
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        *out = nullptr;
        OPAL_TRY(capi::check_context(context, "context"));
        opal_prt_asset_desc d;
        OPAL_TRY(core::read_struct(&context->core, desc, OPAL_STRUCTURE_TYPE_PRT_ASSET_DESC,
                                   sizeof(opal_prt_asset_desc), "desc", &d));
        OPAL_TRY(core::walk_chain(&context->core, d.header.next, "desc->header.next", nullptr, 0, nullptr));
        asset::Message message;
        if (!asset::validate(d, "desc->", &message))
            return core::fail(&context->core, OPAL_ERROR_INVALID_ARGUMENT, message.id, "%s", message.text);
        return make_asset(context, out, [&](opal_prt_asset_t* a) -> opal_result {
            asset::copy_from(d, &a->data);
            return OPAL_OK;
        });
    });
}

OPAL_API opal_result opal_prt_asset_destroy(opal_prt_asset a) {
    return capi::guarded("opal_prt_asset_destroy", [&]() -> opal_result {
        OPAL_TRY(check_asset(a, "asset"));
        capi::unregister_handle(a);
        delete_asset(a);
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_prt_asset_get_desc(opal_prt_asset a, opal_prt_asset_desc* out) {
    return capi::guarded("opal_prt_asset_get_desc", [&]() -> opal_result {
        OPAL_TRY(check_asset(a, "asset"));
        OPAL_TRY(core::check_output_struct(nullptr, out, OPAL_STRUCTURE_TYPE_PRT_ASSET_DESC,
                                           sizeof(opal_prt_asset_desc), "out"));
        opal_prt_asset_desc d{};
        d.header.type = out->header.type;
        d.header.size = out->header.size;
        asset::describe(a->data, &a->glossy_view, a->grid_views.data(), &d);
        *out = d;
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_prt_asset_save_memory(opal_prt_asset a, const opal_prt_asset_save_desc* desc,
                                                void* buffer, uint64_t capacity, uint64_t* size) {
    return capi::guarded("opal_prt_asset_save_memory", [&]() -> opal_result {
        OPAL_TRY(check_asset(a, "asset"));
        OPAL_TRY(core::check_not_null(nullptr, size, "size"));
        asset::SaveOptions options;
        OPAL_TRY(read_save_options(desc, &options));
        std::lock_guard<std::mutex> lock(a->mutex);
        OPAL_TRY(encode_cached(a, options, "opal_prt_asset_save_memory"));
        *size = a->encoded.size();
        if (!buffer) return OPAL_OK;
        if (capacity < a->encoded.size())
            return core::fail(&a->context->core, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL,
                              "capacity is %llu bytes but the file needs %llu", (unsigned long long)capacity,
                              (unsigned long long)a->encoded.size());
        std::memcpy(buffer, a->encoded.data(), a->encoded.size());
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_prt_asset_save_file(opal_prt_asset a, const opal_prt_asset_save_desc* desc,
                                              const char* path) {
    return capi::guarded("opal_prt_asset_save_file", [&]() -> opal_result {
        OPAL_TRY(check_asset(a, "asset"));
        OPAL_TRY(core::check_not_null(nullptr, path, "path"));
        asset::SaveOptions options;
        OPAL_TRY(read_save_options(desc, &options));
        std::lock_guard<std::mutex> lock(a->mutex);
        OPAL_TRY(encode_cached(a, options, "opal_prt_asset_save_file"));
        const std::string temporary = std::string(path) + ".tmp";
        std::FILE* file = std::fopen(temporary.c_str(), "wb");
        if (!file)
            return core::fail(&a->context->core, OPAL_ERROR_IO, OPAL_MESSAGE_IO_FAILED,
                              "opal_prt_asset_save_file: cannot create \"%s\": %s", temporary.c_str(), std::strerror(errno));
        const size_t written = std::fwrite(a->encoded.data(), 1, a->encoded.size(), file);
        const int write_errno = errno;
        const bool closed = std::fclose(file) == 0;
        if (written != a->encoded.size() || !closed) {
            std::remove(temporary.c_str());
            return core::fail(&a->context->core, OPAL_ERROR_IO, OPAL_MESSAGE_IO_FAILED,
                              "opal_prt_asset_save_file: cannot write \"%s\": %s", temporary.c_str(), std::strerror(written != a->encoded.size() ? write_errno : errno));
        }
        if (std::rename(temporary.c_str(), path) != 0) {
            const int rename_errno = errno;
            std::remove(temporary.c_str());
            return core::fail(&a->context->core, OPAL_ERROR_IO, OPAL_MESSAGE_IO_FAILED,
                              "opal_prt_asset_save_file: cannot rename \"%s\" to \"%s\": %s", temporary.c_str(), path, std::strerror(rename_errno));
        }
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_prt_asset_load_memory(opal_context context, const void* data, uint64_t size,
                                                opal_prt_asset* out) {
    return capi::guarded("opal_prt_asset_load_memory", [&]() -> opal_result {
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        *out = nullptr;
        OPAL_TRY(capi::check_context(context, "context"));
        OPAL_TRY(core::check_not_null(&context->core, data, "data"));
        if (size > uint64_t(SIZE_MAX))
            return core::fail(&context->core, OPAL_ERROR_CORRUPT_DATA, OPAL_MESSAGE_PRT_ASSET_TOO_LARGE,
                              "opal_prt_asset_load_memory: %llu bytes is more than this process can address",
                              (unsigned long long)size);
        return make_asset(context, out, [&](opal_prt_asset_t* a) -> opal_result {
            return decode_into(context, static_cast<const uint8_t*>(data), size_t(size), a,
                               "opal_prt_asset_load_memory");
        });
    });
}

OPAL_API opal_result opal_prt_asset_load_file(opal_context context, const char* path, opal_prt_asset* out) {
    return capi::guarded("opal_prt_asset_load_file", [&]() -> opal_result {
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        *out = nullptr;
        OPAL_TRY(capi::check_context(context, "context"));
        OPAL_TRY(core::check_not_null(&context->core, path, "path"));
        std::vector<uint8_t> bytes;
        OPAL_TRY(read_asset_file(context, path, &bytes));
        const std::string what = std::string("opal_prt_asset_load_file(\"") + path + "\")";
        return make_asset(context, out, [&](opal_prt_asset_t* a) -> opal_result {
            return decode_into(context, bytes.data(), bytes.size(), a, what.c_str());
        });
    });
}

OPAL_API opal_result opal_prt_asset_lighting_desc(opal_prt_asset asset, const float* specular_color,
                                                  opal_prt_lighting_desc* out) {
    return capi::guarded("opal_prt_asset_lighting_desc", [&]() -> opal_result {
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        OPAL_TRY(check_asset(asset, "asset"));
        const core::Context* ctx = &asset->context->core;
        if (specular_color) {
            OPAL_TRY(core::check_finite(ctx, specular_color, 3, "specular_color"));
            for (int c = 0; c < 3; ++c)
                if (specular_color[c] < 0.0f)
                    return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_SPECULAR_COLOR,
                                      "specular_color[%d] is %g; it must be >= 0", c, double(specular_color[c]));
        }
        opal_prt_asset_desc contents;
        std::memset(&contents, 0, sizeof(contents));
        contents.header.type = OPAL_STRUCTURE_TYPE_PRT_ASSET_DESC;
        contents.header.size = sizeof(contents);
        OPAL_TRY(opal_prt_asset_get_desc(asset, &contents));

        opal_prt_lighting_desc desc;
        std::memset(&desc, 0, sizeof(desc));
        desc.header.type = OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC;
        desc.header.size = sizeof(desc);
        desc.positions = contents.mesh.positions;
        desc.indices = contents.mesh.indices;
        desc.vertex_count = contents.mesh.vertex_count;
        desc.triangle_count = contents.mesh.triangle_count;
        const opal_prt_transfer_view& t = contents.transfer;
        if (t.coefficients) {
            desc.transfer = t.coefficients;
            desc.transfer_count = uint64_t(contents.mesh.vertex_count) * t.channels * t.order * t.order;
            desc.order = t.order;
            desc.channels = t.channels;
            if (t.flags & OPAL_PRT_TRANSFER_ALBEDO_FACTORED) desc.albedos = contents.mesh.albedos;
        }
        if (const opal_prt_glossy_view* g = contents.glossy) {
            if (t.coefficients && g->light_order != t.order)
                return core::fail(ctx, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_PRT_ASSET_MIXED_ORDERS,
                                  "asset's glossy matrices take order-%u light but its diffuse transfer is order %u; "
                                  "one lighting object draws both at one order",
                                  g->light_order, t.order);
            desc.order = g->light_order;
            desc.normals = contents.mesh.normals;
            desc.glossy = &g->cpca;
            desc.glossy_order = g->transferred_order;
            desc.glossy_channels = g->channels;
            for (int c = 0; c < 3; ++c) desc.specular_color[c] = specular_color ? specular_color[c] : 1.0f;
            if (g->flags & OPAL_PRT_GLOSSY_APPLY_LOBE) {
                for (uint32_t l = 0; l < g->transferred_order && l < OPAL_SH_MAX_ORDER; ++l)
                    desc.glossy_band_factors[l] = 1.0f;  // the rest stay 0, as the runtime requires
            } else {
                OPAL_TRY(opal_prt_glossy_lobe(g->transferred_order, g->lobe_parameter, desc.glossy_band_factors,
                                              OPAL_SH_MAX_ORDER));
            }
        }
        *out = desc;
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_prt_lighting_create_from_asset(opal_backend backend, opal_prt_asset asset,
                                                         const float* specular_color, opal_prt_lighting* out) {
    return capi::guarded("opal_prt_lighting_create_from_asset", [&]() -> opal_result {
        OPAL_TRY(core::check_not_null(nullptr, out, "out"));
        *out = nullptr;
        OPAL_TRY(capi::check_backend(backend, "backend"));
        OPAL_TRY(check_asset(asset, "asset"));
        if (asset->context != backend->context)
            return core::fail(&backend->context->core, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PRT_ASSET_OTHER_CONTEXT,
                              "asset belongs to another context than backend");
        opal_prt_lighting_desc desc;
        OPAL_TRY(opal_prt_asset_lighting_desc(asset, specular_color, &desc));
        return opal_prt_lighting_create(backend, &desc, out);
    });
}

}  // extern "C"
