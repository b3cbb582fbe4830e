// Bad input to every PrtLighting runtime entry point (opal_prt.h, "runtime"), on the null
// backend: NULLs, wrong struct type/size, chained structs, stale handles, counts that do not
// match the order, NaN/inf, non-rotation model matrices, wrong call order. Each must return the
// documented error with a message naming the argument, write nothing to outputs, and leave the
// lighting as it was.
#include <opal/opal.h>
#include <opal/opal_gl.h>
#include <opal/opal_prt.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

namespace {

class PrtRuntimeBadInput : public ::testing::Test {
protected:
    void SetUp() override {
        opal_context_desc desc;
        ASSERT_EQ(opal_context_desc_defaults(&desc), OPAL_OK);
        ASSERT_EQ(opal_context_create(&desc, &context_), OPAL_OK);
        opal_null_backend_desc null_desc;
        opal_null_backend_desc_defaults(&null_desc);
        ASSERT_EQ(opal_backend_create_null(context_, &null_desc, &backend_), OPAL_OK);
        // A tetrahedron with order-3 RGB transfer.
        positions_ = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
        indices_ = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
        transfer_.assign(4 * 3 * 9, 0.1f);
        albedos_.assign(12, 0.5f);
        desc_ = {};
        desc_.header = {OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC, sizeof(desc_), nullptr};
        desc_.positions = positions_.data();
        desc_.indices = indices_.data();
        desc_.transfer = transfer_.data();
        desc_.albedos = albedos_.data();
        desc_.transfer_count = transfer_.size();
        desc_.vertex_count = 4;
        desc_.triangle_count = 4;
        desc_.order = 3;
        desc_.channels = 3;
        opal_frame_desc_defaults(&frame_);
        opal_prt_render_desc_defaults(&render_);
        light_.assign(27, 0.0f);
        light_[0] = light_[9] = light_[18] = 3.544908f;
    }
    void TearDown() override {
        if (lighting_) {
            EXPECT_EQ(opal_prt_lighting_destroy(lighting_), OPAL_OK);
        }
        EXPECT_EQ(opal_backend_destroy(backend_), OPAL_OK);
        EXPECT_EQ(opal_context_destroy(context_), OPAL_OK);
    }

    static void expect_rejected(opal_result result, uint32_t id, const char* argument) {
        EXPECT_EQ(result, OPAL_ERROR_INVALID_ARGUMENT) << argument;
        EXPECT_EQ(opal_get_last_message_id(), id) << argument << ": " << opal_get_last_error_message();
        EXPECT_NE(std::strstr(opal_get_last_error_message(), argument), nullptr)
            << "message \"" << opal_get_last_error_message() << "\" does not name " << argument;
    }

    // Creation with `desc` must fail naming `argument` and leave the output NULL.
    void expect_create_rejected(const opal_prt_lighting_desc& desc, uint32_t id, const char* argument) {
        opal_prt_lighting out = reinterpret_cast<opal_prt_lighting>(this);
        expect_rejected(opal_prt_lighting_create(backend_, &desc, &out), id, argument);
        EXPECT_EQ(out, nullptr) << argument;
    }

    // The tetrahedron as an asset (shadowed RGB transfer, albedo factored out); its arrays are
    // the fixture's.
    opal_prt_asset_desc tetrahedron_asset_desc() const {
        opal_prt_asset_desc a;
        std::memset(&a, 0, sizeof(a));
        a.header = {OPAL_STRUCTURE_TYPE_PRT_ASSET_DESC, sizeof(a), nullptr};
        a.mesh.positions = positions_.data();
        a.mesh.normals = normals_.data();
        a.mesh.albedos = albedos_.data();
        a.mesh.indices = indices_.data();
        a.mesh.vertex_count = 4;
        a.mesh.triangle_count = 4;
        a.transfer.coefficients = transfer_.data();
        a.transfer.order = 3;
        a.transfer.channels = 3;
        a.transfer.mode = OPAL_PRT_BAKE_MODE_SHADOWED;
        a.transfer.flags = OPAL_PRT_TRANSFER_ALBEDO_FACTORED;
        a.transfer.sample_layout = OPAL_PRT_SAMPLE_LAYOUT_PER_VERTEX;
        return a;
    }

    void create() { ASSERT_EQ(opal_prt_lighting_create(backend_, &desc_, &lighting_), OPAL_OK) << opal_get_last_error_message(); }

    opal_result render() { return opal_prt_lighting_render(lighting_, &frame_, &render_); }

    opal_context context_ = nullptr;
    opal_backend backend_ = nullptr;
    opal_prt_lighting lighting_ = nullptr;
    std::vector<float> positions_, transfer_, albedos_, light_;
    const std::vector<float> normals_ = {-1, -1, -1, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    std::vector<uint32_t> indices_;
    opal_prt_lighting_desc desc_;
    opal_frame_desc frame_;
    opal_prt_render_desc render_;
};

TEST_F(PrtRuntimeBadInput, CreateRejectsNullsHeadersAndStaleBackends) {
    opal_prt_lighting out = nullptr;
    expect_rejected(opal_prt_lighting_create(backend_, &desc_, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "out");
    expect_rejected(opal_prt_lighting_create(nullptr, &desc_, &out), OPAL_MESSAGE_NULL_ARGUMENT, "backend");
    expect_rejected(opal_prt_lighting_create(reinterpret_cast<opal_backend>(&out), &desc_, &out),
                    OPAL_MESSAGE_INVALID_HANDLE, "backend");
    expect_rejected(opal_prt_lighting_create(backend_, nullptr, &out), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    EXPECT_EQ(out, nullptr);
    opal_prt_lighting_desc d = desc_;
    d.header.type = OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC;
    expect_create_rejected(d, OPAL_MESSAGE_WRONG_STRUCT_TYPE, "desc");
    d = desc_;
    d.header.size = 8;
    expect_create_rejected(d, OPAL_MESSAGE_WRONG_STRUCT_SIZE, "desc");
    d = desc_;
    opal_prt_render_desc chained;
    opal_prt_render_desc_defaults(&chained);
    d.header.next = &chained;
    expect_create_rejected(d, OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "desc->header.next");
}

TEST_F(PrtRuntimeBadInput, CreateRejectsBadMeshAndTransfer) {
    opal_prt_lighting_desc d = desc_;
    d.positions = nullptr;
    expect_create_rejected(d, OPAL_MESSAGE_NULL_ARGUMENT, "desc->positions");
    d = desc_;
    d.indices = nullptr;
    expect_create_rejected(d, OPAL_MESSAGE_NULL_ARGUMENT, "desc->indices");
    d = desc_;
    d.transfer = nullptr;
    expect_create_rejected(d, OPAL_MESSAGE_NULL_ARGUMENT, "desc->transfer");
    d = desc_;
    d.vertex_count = 0;
    expect_create_rejected(d, OPAL_MESSAGE_ZERO_SIZE, "desc->vertex_count");
    d = desc_;
    d.triangle_count = 0;
    expect_create_rejected(d, OPAL_MESSAGE_ZERO_SIZE, "desc->triangle_count");
    for (uint32_t order : {0u, 1u, 7u}) {
        d = desc_;
        d.order = order;
        expect_create_rejected(d, OPAL_MESSAGE_PRT_SH_ORDER, "desc->order");
    }
    d = desc_;
    d.channels = 2;
    expect_create_rejected(d, OPAL_MESSAGE_PRT_CHANNELS, "desc->channels");
    d = desc_;
    d.triangle_count = UINT32_MAX / 3 + 1;  // refused before any index is read
    expect_create_rejected(d, OPAL_MESSAGE_PRT_TOO_MANY_TRIANGLES, "desc->triangle_count");
    // Order mismatch: the same floats described as order-2 (or order-4) transfer.
    d = desc_;
    d.order = 2;
    expect_create_rejected(d, OPAL_MESSAGE_PRT_TRANSFER_COUNT, "desc->transfer_count");
    d = desc_;
    d.order = 4;
    expect_create_rejected(d, OPAL_MESSAGE_PRT_TRANSFER_COUNT, "desc->transfer_count");
    d = desc_;
    d.channels = 1;
    expect_create_rejected(d, OPAL_MESSAGE_PRT_TRANSFER_COUNT, "desc->transfer_count");

    std::vector<float> bad = positions_;
    bad[7] = NAN;
    d = desc_;
    d.positions = bad.data();
    expect_create_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->positions[7]");
    std::vector<float> bad_transfer = transfer_;
    bad_transfer[50] = INFINITY;
    d = desc_;
    d.transfer = bad_transfer.data();
    expect_create_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->transfer[50]");
    std::vector<float> bad_albedo = albedos_;
    bad_albedo[4] = -0.5f;
    d = desc_;
    d.albedos = bad_albedo.data();
    expect_create_rejected(d, OPAL_MESSAGE_PRT_ALBEDO, "desc->albedos");
    bad_albedo[4] = NAN;
    expect_create_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->albedos[4]");
    std::vector<uint32_t> bad_indices = indices_;
    bad_indices[10] = 4;
    d = desc_;
    d.indices = bad_indices.data();
    expect_create_rejected(d, OPAL_MESSAGE_PRT_TRIANGLE_INDEX, "triangle 3");
    // Nothing half-made: no lighting is alive, so the backend can still be destroyed in TearDown.
}

// The host's own buffers (opal_prt_host_geometry, any non-zero handles on the null backend):
// positions and indices may then be NULL; every field of a bad layout is refused by name.
TEST_F(PrtRuntimeBadInput, HostGeometryReplacesPositionsAndRejectsBadLayouts) {
    opal_prt_host_geometry g = {};
    g.header = {OPAL_STRUCTURE_TYPE_PRT_HOST_GEOMETRY, sizeof(g), nullptr};
    g.position_buffer = 11;
    g.index_buffer = 12;
    g.position_buffer_size = 4 * 16;
    g.position_offset = 4;
    g.position_stride = 16;
    g.index_type = OPAL_PRT_INDEX_TYPE_UINT16;
    g.index_buffer_size = 24 + 2;
    g.index_offset = 2;
    g.index_count = 12;
    opal_prt_lighting_desc d = desc_;
    d.header.next = &g;
    d.positions = nullptr;
    d.indices = nullptr;
    d.triangle_count = 0;
    ASSERT_EQ(opal_prt_lighting_create(backend_, &d, &lighting_), OPAL_OK) << opal_get_last_error_message();
    ASSERT_EQ(opal_prt_lighting_set_sh(lighting_, 3, light_.data(), 27), OPAL_OK);
    EXPECT_EQ(render(), OPAL_OK) << opal_get_last_error_message();

    const auto rejected = [&](const opal_prt_host_geometry& bad, uint32_t id, const char* argument) {
        opal_prt_lighting_desc copy = d;
        copy.header.next = &bad;
        expect_create_rejected(copy, id, argument);
    };
    opal_prt_host_geometry bad = g;
    bad.header.type = OPAL_STRUCTURE_TYPE_PRT_RENDER_DESC;
    EXPECT_EQ(opal_prt_lighting_create(backend_, &d, nullptr), OPAL_ERROR_INVALID_ARGUMENT);
    {
        opal_prt_lighting_desc copy = d;
        copy.header.next = &bad;
        opal_prt_lighting out = nullptr;
        EXPECT_EQ(opal_prt_lighting_create(backend_, &copy, &out), OPAL_ERROR_INVALID_ARGUMENT);
        EXPECT_EQ(opal_get_last_message_id(), OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT) << opal_get_last_error_message();
    }
    bad = g;
    bad.header.size = 16;
    rejected(bad, OPAL_MESSAGE_WRONG_STRUCT_SIZE, "opal_prt_host_geometry");
    bad = g;
    bad.header.next = &render_;  // the desc's chain goes on through the geometry
    rejected(bad, OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "desc->header.next");
    bad = g;
    bad.position_buffer = 0;
    rejected(bad, OPAL_MESSAGE_NULL_ARGUMENT, "host_geometry->position_buffer");
    bad = g;
    bad.index_buffer = 0;
    rejected(bad, OPAL_MESSAGE_NULL_ARGUMENT, "host_geometry->index_buffer");
    for (uint32_t stride : {0u, 8u, 14u, 2052u}) {
        bad = g;
        bad.position_stride = stride;
        rejected(bad, OPAL_MESSAGE_PRT_HOST_GEOMETRY_STRIDE, "host_geometry->position_stride");
    }
    bad = g;
    bad.position_offset = 6;
    rejected(bad, OPAL_MESSAGE_PRT_HOST_GEOMETRY_ALIGNMENT, "host_geometry->position_offset");
    bad = g;
    bad.index_type = 2;
    rejected(bad, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "host_geometry->index_type");
    bad = g;
    bad.index_offset = 3;
    rejected(bad, OPAL_MESSAGE_PRT_HOST_GEOMETRY_ALIGNMENT, "host_geometry->index_offset");
    bad = g;
    bad.index_type = OPAL_PRT_INDEX_TYPE_UINT32;  // offset 2 is not a multiple of 4
    rejected(bad, OPAL_MESSAGE_PRT_HOST_GEOMETRY_ALIGNMENT, "host_geometry->index_offset");
    for (uint32_t count : {0u, 10u}) {
        bad = g;
        bad.index_count = count;
        rejected(bad, OPAL_MESSAGE_PRT_HOST_GEOMETRY_INDEX_COUNT, "host_geometry->index_count");
    }
    bad = g;
    bad.position_buffer_size = 4 * 16 - 1;  // the last position ends at byte 4 + 3 * 16 + 12 = 64
    rejected(bad, OPAL_MESSAGE_PRT_HOST_GEOMETRY_OUT_OF_BOUNDS, "position_buffer_size");
    bad = g;
    bad.index_buffer_size = 25;
    rejected(bad, OPAL_MESSAGE_PRT_HOST_GEOMETRY_OUT_OF_BOUNDS, "index_buffer_size");
    bad = g;
    bad.position_offset = uint64_t(1) << 63;
    rejected(bad, OPAL_MESSAGE_PRT_HOST_GEOMETRY_OUT_OF_BOUNDS, "beyond any buffer");
    bad = g;
    bad.reserved = 1;
    rejected(bad, OPAL_MESSAGE_RESERVED_NOT_ZERO, "host_geometry->reserved");
    // One buffer as a host resource and the other not (the check runs before the resource is read).
    opal_host_buffer resource;
    std::memset(&resource, 0, sizeof resource);
    bad = g;
    bad.position_resource = &resource;
    rejected(bad, OPAL_MESSAGE_PRT_HOST_GEOMETRY_MIXED, "host_geometry->index_resource");
    // 16-bit indices cannot reach a mesh of more than 65536 vertices.
    std::vector<float> many(size_t(70000) * 9, 0.1f);
    opal_prt_lighting_desc big = d;
    big.vertex_count = 70000;
    big.transfer = many.data();
    big.transfer_count = many.size();
    big.channels = 1;
    big.albedos = nullptr;
    bad = g;
    bad.position_buffer_size = 0;
    big.header.next = &bad;
    expect_create_rejected(big, OPAL_MESSAGE_PRT_HOST_GEOMETRY_INDEX_TYPE, "needs 32-bit indices");
    // Without host geometry the positions are required again.
    opal_prt_lighting_desc plain = d;
    plain.header.next = nullptr;
    expect_create_rejected(plain, OPAL_MESSAGE_NULL_ARGUMENT, "desc->positions");
}

// opal_prt_asset_lighting_desc gives the desc create_from_asset uses: creating from it (here
// with host geometry chained) works, and its errors name the argument.
TEST_F(PrtRuntimeBadInput, AssetLightingDescFeedsCreateWithHostGeometry) {
    const opal_prt_asset_desc a = tetrahedron_asset_desc();
    opal_prt_asset asset = nullptr;
    ASSERT_EQ(opal_prt_asset_create(context_, &a, &asset), OPAL_OK) << opal_get_last_error_message();
    opal_prt_lighting_desc d;
    std::memset(&d, 0xCD, sizeof(d));
    ASSERT_EQ(opal_prt_asset_lighting_desc(asset, nullptr, &d), OPAL_OK) << opal_get_last_error_message();
    EXPECT_EQ(d.header.type, uint32_t(OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC));
    EXPECT_EQ(d.header.size, uint32_t(sizeof(d)));
    EXPECT_EQ(d.header.next, nullptr);
    EXPECT_EQ(d.vertex_count, 4u);
    EXPECT_EQ(d.triangle_count, 4u);
    EXPECT_EQ(d.order, 3u);
    EXPECT_EQ(d.channels, 3u);
    EXPECT_EQ(d.transfer_count, transfer_.size());
    ASSERT_NE(d.transfer, nullptr);
    EXPECT_EQ(std::memcmp(d.transfer, transfer_.data(), transfer_.size() * 4), 0);
    ASSERT_NE(d.albedos, nullptr);  // albedo factored out: the runtime multiplies it back
    EXPECT_EQ(d.glossy, nullptr);
    EXPECT_EQ(d.reserved, 0u);

    opal_prt_host_geometry g = {};
    g.header = {OPAL_STRUCTURE_TYPE_PRT_HOST_GEOMETRY, sizeof(g), nullptr};
    g.position_buffer = g.index_buffer = 3;
    g.position_stride = 12;
    g.index_count = 12;
    d.header.next = &g;
    ASSERT_EQ(opal_prt_lighting_create(backend_, &d, &lighting_), OPAL_OK) << opal_get_last_error_message();

    expect_rejected(opal_prt_asset_lighting_desc(asset, nullptr, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "out");
    expect_rejected(opal_prt_asset_lighting_desc(nullptr, nullptr, &d), OPAL_MESSAGE_NULL_ARGUMENT, "asset");
    const float nan_color[3] = {1.0f, NAN, 1.0f};
    expect_rejected(opal_prt_asset_lighting_desc(asset, nan_color, &d), OPAL_MESSAGE_NOT_FINITE, "specular_color");
    EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_OK);
    expect_rejected(opal_prt_asset_lighting_desc(asset, nullptr, &d), OPAL_MESSAGE_INVALID_HANDLE, "asset");
}

TEST_F(PrtRuntimeBadInput, DestroyRejectsNullAndStaleAndBackendWaitsForIt) {
    expect_rejected(opal_prt_lighting_destroy(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "lighting");
    create();
    EXPECT_EQ(opal_backend_destroy(backend_), OPAL_ERROR_INVALID_STATE);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_OBJECTS_STILL_ALIVE));
    ASSERT_EQ(opal_prt_lighting_destroy(lighting_), OPAL_OK);
    expect_rejected(opal_prt_lighting_destroy(lighting_), OPAL_MESSAGE_INVALID_HANDLE, "lighting");
    expect_rejected(opal_prt_lighting_set_sh(lighting_, 3, light_.data(), 27), OPAL_MESSAGE_INVALID_HANDLE, "lighting");
    expect_rejected(render(), OPAL_MESSAGE_INVALID_HANDLE, "lighting");
    lighting_ = nullptr;
}

TEST_F(PrtRuntimeBadInput, SetShRejectsBadLightingAndKeepsState) {
    expect_rejected(opal_prt_lighting_set_sh(nullptr, 3, light_.data(), 27), OPAL_MESSAGE_NULL_ARGUMENT, "lighting");
    create();
    expect_rejected(opal_prt_lighting_set_sh(lighting_, 1, light_.data(), 27), OPAL_MESSAGE_PRT_SH_ORDER, "order");
    expect_rejected(opal_prt_lighting_set_sh(lighting_, 7, light_.data(), 27), OPAL_MESSAGE_PRT_SH_ORDER, "order");
    expect_rejected(opal_prt_lighting_set_sh(lighting_, 3, nullptr, 27), OPAL_MESSAGE_NULL_ARGUMENT, "coefficients");
    expect_rejected(opal_prt_lighting_set_sh(lighting_, 3, light_.data(), 26), OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL, "count");
    std::vector<float> nan_light = light_;
    nan_light[13] = NAN;
    expect_rejected(opal_prt_lighting_set_sh(lighting_, 3, nan_light.data(), 27), OPAL_MESSAGE_NOT_FINITE,
                    "coefficients[13]");
    // Every set failed, so there is still no lighting: render is INVALID_STATE.
    EXPECT_EQ(render(), OPAL_ERROR_INVALID_STATE);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_NO_LIGHT)) << opal_get_last_error_message();
    // Orders below and above the transfer's are accepted (zero-filled / truncated).
    std::vector<float> order2(12, 1.0f), order6(108, 0.5f);
    EXPECT_EQ(opal_prt_lighting_set_sh(lighting_, 2, order2.data(), 12), OPAL_OK);
    EXPECT_EQ(opal_prt_lighting_set_sh(lighting_, 6, order6.data(), 108), OPAL_OK);
    EXPECT_EQ(render(), OPAL_OK) << opal_get_last_error_message();
}

TEST_F(PrtRuntimeBadInput, SetMapsRejectBadDescs) {
    std::vector<float> pixels(8 * 4 * 3, 1.0f);
    opal_sh_equirect_desc equirect = {};
    equirect.header = {OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC, sizeof(equirect), nullptr};
    equirect.pixels = pixels.data();
    equirect.width = 8;
    equirect.height = 4;
    expect_rejected(opal_prt_lighting_set_equirect(nullptr, &equirect), OPAL_MESSAGE_NULL_ARGUMENT, "lighting");
    create();
    expect_rejected(opal_prt_lighting_set_equirect(lighting_, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    opal_sh_equirect_desc e = equirect;
    e.header.type = OPAL_STRUCTURE_TYPE_SH_CUBEMAP_DESC;
    expect_rejected(opal_prt_lighting_set_equirect(lighting_, &e), OPAL_MESSAGE_WRONG_STRUCT_TYPE, "desc");
    e = equirect;
    e.order = 9;
    expect_rejected(opal_prt_lighting_set_equirect(lighting_, &e), OPAL_MESSAGE_PRT_SH_ORDER, "desc->order");
    e = equirect;
    e.width = 0;
    expect_rejected(opal_prt_lighting_set_equirect(lighting_, &e), OPAL_MESSAGE_ZERO_SIZE, "width");
    pixels[17] = NAN;
    expect_rejected(opal_prt_lighting_set_equirect(lighting_, &equirect), OPAL_MESSAGE_NOT_FINITE, "row 0, column 5");
    pixels[17] = 1.0f;

    std::vector<float> faces(6 * 2 * 2 * 3, 1.0f);
    opal_sh_cubemap_desc cube = {};
    cube.header = {OPAL_STRUCTURE_TYPE_SH_CUBEMAP_DESC, sizeof(cube), nullptr};
    for (int f = 0; f < 6; ++f) cube.faces[f] = &faces[size_t(f) * 12];
    cube.size = 2;
    expect_rejected(opal_prt_lighting_set_cubemap(nullptr, &cube), OPAL_MESSAGE_NULL_ARGUMENT, "lighting");
    expect_rejected(opal_prt_lighting_set_cubemap(lighting_, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    opal_sh_cubemap_desc c = cube;
    c.faces[3] = nullptr;
    expect_rejected(opal_prt_lighting_set_cubemap(lighting_, &c), OPAL_MESSAGE_NULL_ARGUMENT, "desc->faces[3]");
    c = cube;
    c.order = 1;
    expect_rejected(opal_prt_lighting_set_cubemap(lighting_, &c), OPAL_MESSAGE_PRT_SH_ORDER, "desc->order");
    EXPECT_EQ(render(), OPAL_ERROR_INVALID_STATE);  // no map was accepted

    EXPECT_EQ(opal_prt_lighting_set_equirect(lighting_, &equirect), OPAL_OK) << opal_get_last_error_message();
    EXPECT_EQ(opal_prt_lighting_set_cubemap(lighting_, &cube), OPAL_OK) << opal_get_last_error_message();
    EXPECT_EQ(render(), OPAL_OK) << opal_get_last_error_message();
}

TEST_F(PrtRuntimeBadInput, RenderRejectsBadArgumentsAndWrongOrder) {
    expect_rejected(opal_prt_lighting_render(nullptr, &frame_, &render_), OPAL_MESSAGE_NULL_ARGUMENT, "lighting");
    expect_rejected(opal_prt_render_desc_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    create();
    EXPECT_EQ(render(), OPAL_ERROR_INVALID_STATE) << "render before any lighting is set";
    ASSERT_EQ(opal_prt_lighting_set_sh(lighting_, 3, light_.data(), 27), OPAL_OK);
    EXPECT_EQ(render(), OPAL_OK) << opal_get_last_error_message();

    expect_rejected(opal_prt_lighting_render(lighting_, nullptr, &render_), OPAL_MESSAGE_NULL_ARGUMENT, "frame");
    expect_rejected(opal_prt_lighting_render(lighting_, &frame_, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    opal_prt_render_desc r = render_;
    r.header.type = OPAL_STRUCTURE_TYPE_FRAME_DESC;
    expect_rejected(opal_prt_lighting_render(lighting_, &frame_, &r), OPAL_MESSAGE_WRONG_STRUCT_TYPE, "desc");
    r = render_;
    r.header.next = &frame_;
    expect_rejected(opal_prt_lighting_render(lighting_, &frame_, &r), OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT,
                    "desc->header.next");
    r = render_;
    r.model[5] = NAN;
    expect_rejected(opal_prt_lighting_render(lighting_, &frame_, &r), OPAL_MESSAGE_NOT_FINITE, "desc->model[5]");
    r = render_;
    r.model[4] = 0.5f;  // shear
    expect_rejected(opal_prt_lighting_render(lighting_, &frame_, &r), OPAL_MESSAGE_PRT_MODEL_NOT_ROTATION_SCALE, "desc->model");
    r = render_;
    r.model[0] = -1.0f;  // a mirror
    expect_rejected(opal_prt_lighting_render(lighting_, &frame_, &r), OPAL_MESSAGE_PRT_MODEL_NOT_ROTATION_SCALE, "desc->model");
    r = render_;
    r.model[3] = 0.25f;  // projective
    expect_rejected(opal_prt_lighting_render(lighting_, &frame_, &r), OPAL_MESSAGE_PRT_MODEL_NOT_AFFINE, "desc->model");
    r = render_;
    r.model[8] = r.model[9] = r.model[10] = 0.0f;
    expect_rejected(opal_prt_lighting_render(lighting_, &frame_, &r), OPAL_MESSAGE_PRT_MODEL_NOT_ROTATION_SCALE, "column 2");
    r = render_;
    r.exposure = -1.0f;
    expect_rejected(opal_prt_lighting_render(lighting_, &frame_, &r), OPAL_MESSAGE_PRT_EXPOSURE, "desc->exposure");
    r.exposure = INFINITY;
    expect_rejected(opal_prt_lighting_render(lighting_, &frame_, &r), OPAL_MESSAGE_NOT_FINITE, "desc->exposure");
    r = render_;
    r.reserved = 1;
    expect_rejected(opal_prt_lighting_render(lighting_, &frame_, &r), OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved");
    opal_frame_desc f = frame_;
    f.projection[0] = NAN;
    expect_rejected(opal_prt_lighting_render(lighting_, &f, &render_), OPAL_MESSAGE_NOT_FINITE, "frame->projection");

    // A scaled, rotated, translated model and a zero desc (defaults) are fine.
    r = render_;
    r.model[0] = 0.0f, r.model[1] = 2.0f, r.model[4] = -3.0f, r.model[5] = 0.0f, r.model[10] = 0.5f;
    r.model[12] = 4.0f;
    EXPECT_EQ(opal_prt_lighting_render(lighting_, &frame_, &r), OPAL_OK) << opal_get_last_error_message();
    opal_prt_render_desc zero = {};
    zero.header = {OPAL_STRUCTURE_TYPE_PRT_RENDER_DESC, sizeof(zero), nullptr};
    EXPECT_EQ(opal_prt_lighting_render(lighting_, &frame_, &zero), OPAL_OK) << opal_get_last_error_message();
}

TEST_F(PrtRuntimeBadInput, DefaultsAndMonochromeWithoutAlbedo) {
    opal_prt_render_desc r;
    ASSERT_EQ(opal_prt_render_desc_defaults(&r), OPAL_OK);
    EXPECT_EQ(r.header.type, uint32_t(OPAL_STRUCTURE_TYPE_PRT_RENDER_DESC));
    EXPECT_EQ(r.header.size, uint32_t(sizeof(r)));
    EXPECT_EQ(r.exposure, 1.0f);
    for (int i = 0; i < 16; ++i) EXPECT_EQ(r.model[i], (i % 5 == 0) ? 1.0f : 0.0f);
    desc_.channels = 1;
    desc_.transfer_count = 4 * 9;
    desc_.albedos = nullptr;
    create();
    ASSERT_EQ(opal_prt_lighting_set_sh(lighting_, 3, light_.data(), 27), OPAL_OK);
    EXPECT_EQ(render(), OPAL_OK) << opal_get_last_error_message();
}

TEST_F(PrtRuntimeBadInput, CreateRejectsBadGlossyTransfer) {
    // One cluster, one PCA vector, one row-major 9 x 9 matrix per vertex (order 3 in and out).
    const uint32_t dimension = 81;
    std::vector<float> normals = positions_, means(dimension, 0.01f), bases(dimension, 0.0f), weights(4, 0.5f);
    normals[0] = normals[1] = normals[2] = 1.0f;  // vertex 0 sits at the origin: give it a normal
    bases[0] = 1.0f;
    std::vector<uint32_t> ids(4, 0);
    opal_prt_cpca_view view = {dimension, 1, 1, 4, means.data(), bases.data(), ids.data(), weights.data()};
    opal_prt_lighting_desc glossy = desc_;
    glossy.normals = normals.data();
    glossy.glossy = &view;
    glossy.glossy_order = 3;
    glossy.glossy_channels = 1;

    opal_prt_lighting_desc d = glossy;
    d.normals = nullptr;
    expect_create_rejected(d, OPAL_MESSAGE_NULL_ARGUMENT, "desc->normals");
    std::vector<float> zero_normal = normals;
    zero_normal[3] = zero_normal[4] = zero_normal[5] = 0.0f;
    d = glossy;
    d.normals = zero_normal.data();
    expect_create_rejected(d, OPAL_MESSAGE_ZERO_SIZE, "vertex 1");
    d = glossy;
    d.glossy_order = 7;
    expect_create_rejected(d, OPAL_MESSAGE_PRT_SH_ORDER, "desc->glossy_order");
    d = glossy;
    d.glossy_channels = 2;
    expect_create_rejected(d, OPAL_MESSAGE_PRT_CHANNELS, "desc->glossy_channels");
    d = glossy;
    d.glossy_order = 2;  // order mismatch: 81 floats are not 4 x 9
    expect_create_rejected(d, OPAL_MESSAGE_PRT_CPCA_DIMENSION, "desc->glossy->dimension");
    opal_prt_cpca_view v = view;
    v.sample_count = 3;
    d = glossy;
    d.glossy = &v;
    expect_create_rejected(d, OPAL_MESSAGE_PRT_GLOSSY_SAMPLE_COUNT, "desc->glossy->sample_count");
    v = view;
    v.cluster_count = 0;
    expect_create_rejected(d, OPAL_MESSAGE_ZERO_SIZE, "desc->glossy->cluster_count");
    v = view;
    v.bases = nullptr;
    expect_create_rejected(d, OPAL_MESSAGE_NULL_ARGUMENT, "desc->glossy->bases");
    v = view;
    v.means = nullptr;
    expect_create_rejected(d, OPAL_MESSAGE_NULL_ARGUMENT, "desc->glossy->means");
    std::vector<uint32_t> bad_ids = {0, 0, 1, 0};
    v = view;
    v.cluster_ids = bad_ids.data();
    expect_create_rejected(d, OPAL_MESSAGE_PRT_CPCA_CLUSTER_ID, "desc->glossy->cluster_ids[2]");
    std::vector<float> nan_means = means;
    nan_means[40] = NAN;
    v = view;
    v.means = nan_means.data();
    expect_create_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->glossy->means[40]");
    std::vector<float> nan_weights = weights;
    nan_weights[3] = INFINITY;
    v = view;
    v.weights = nan_weights.data();
    expect_create_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->glossy->weights[3]");
    d = glossy;
    d.specular_color[1] = -0.5f;
    expect_create_rejected(d, OPAL_MESSAGE_PRT_SPECULAR_COLOR, "desc->specular_color[1]");
    d.specular_color[1] = NAN;
    expect_create_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->specular_color[1]");
    d = glossy;
    d.glossy_band_factors[2] = INFINITY;
    expect_create_rejected(d, OPAL_MESSAGE_NOT_FINITE, "desc->glossy_band_factors[2]");
    d = glossy;
    d.glossy_band_factors[3] = 0.5f;  // band 3 of an order-3 exit radiance does not exist
    expect_create_rejected(d, OPAL_MESSAGE_PRT_BAND_FACTORS, "desc->glossy_band_factors[3]");
    d = glossy;
    d.reserved = 1;
    expect_create_rejected(d, OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved");
    d = desc_;
    d.specular_color[0] = 1.0f;
    expect_create_rejected(d, OPAL_MESSAGE_PRT_UNUSED_FIELDS, "specular_color");
    // Glossy fields without a glossy view, and a glossy-only desc that still names a transfer size.
    d = desc_;
    d.glossy_order = 3;
    expect_create_rejected(d, OPAL_MESSAGE_PRT_UNUSED_FIELDS, "desc->glossy_order");
    d = glossy;
    d.transfer = nullptr;
    expect_create_rejected(d, OPAL_MESSAGE_PRT_UNUSED_FIELDS, "desc->transfer_count");

    // Glossy only (no diffuse transfer) and glossy + diffuse both create and render.
    d = glossy;
    d.transfer = nullptr;
    d.transfer_count = 0;
    d.channels = 0;
    ASSERT_EQ(opal_prt_lighting_create(backend_, &d, &lighting_), OPAL_OK) << opal_get_last_error_message();
    ASSERT_EQ(opal_prt_lighting_set_sh(lighting_, 3, light_.data(), 27), OPAL_OK);
    EXPECT_EQ(render(), OPAL_OK) << opal_get_last_error_message();
    ASSERT_EQ(opal_prt_lighting_destroy(lighting_), OPAL_OK);
    lighting_ = nullptr;
    ASSERT_EQ(opal_prt_lighting_create(backend_, &glossy, &lighting_), OPAL_OK) << opal_get_last_error_message();
    ASSERT_EQ(opal_prt_lighting_set_sh(lighting_, 3, light_.data(), 27), OPAL_OK);
    EXPECT_EQ(render(), OPAL_OK) << opal_get_last_error_message();
}


// opal_prt_lighting_create_from_asset: the asset's mesh, transfer and albedos become a lighting
// object that renders; NULL out, stale or foreign assets and bad specular colours are refused.
TEST_F(PrtRuntimeBadInput, CreateFromAssetUsesTheAssetAndRejectsBadHandles) {
    const opal_prt_asset_desc a = tetrahedron_asset_desc();
    opal_prt_asset asset = nullptr;
    ASSERT_EQ(opal_prt_asset_create(context_, &a, &asset), OPAL_OK) << opal_get_last_error_message();

    ASSERT_EQ(opal_prt_lighting_create_from_asset(backend_, asset, nullptr, &lighting_), OPAL_OK)
        << opal_get_last_error_message();
    EXPECT_EQ(opal_prt_lighting_render(lighting_, &frame_, &render_), OPAL_ERROR_INVALID_STATE);  // no light yet
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_PRT_NO_LIGHT));
    ASSERT_EQ(opal_prt_lighting_set_sh(lighting_, 3, light_.data(), 27), OPAL_OK);
    EXPECT_EQ(opal_prt_lighting_render(lighting_, &frame_, &render_), OPAL_OK) << opal_get_last_error_message();

    opal_prt_lighting other = nullptr;
    expect_rejected(opal_prt_lighting_create_from_asset(backend_, asset, nullptr, nullptr), OPAL_MESSAGE_NULL_ARGUMENT,
                    "out");
    const float negative[3] = {1.0f, -0.5f, 1.0f};
    expect_rejected(opal_prt_lighting_create_from_asset(backend_, asset, negative, &other), OPAL_MESSAGE_PRT_SPECULAR_COLOR,
                    "specular_color[1]");
    EXPECT_EQ(other, nullptr);
    expect_rejected(opal_prt_lighting_create_from_asset(backend_, nullptr, nullptr, &other), OPAL_MESSAGE_NULL_ARGUMENT,
                    "asset");

    // An asset of another context.
    opal_context_desc cd;
    ASSERT_EQ(opal_context_desc_defaults(&cd), OPAL_OK);
    opal_context second = nullptr;
    ASSERT_EQ(opal_context_create(&cd, &second), OPAL_OK);
    opal_prt_asset foreign = nullptr;
    ASSERT_EQ(opal_prt_asset_create(second, &a, &foreign), OPAL_OK);
    expect_rejected(opal_prt_lighting_create_from_asset(backend_, foreign, nullptr, &other), OPAL_MESSAGE_PRT_ASSET_OTHER_CONTEXT,
                    "asset");
    EXPECT_EQ(opal_prt_asset_destroy(foreign), OPAL_OK);
    EXPECT_EQ(opal_context_destroy(second), OPAL_OK);

    // The lighting holds its own copy: the asset can go, and a stale asset is refused.
    EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_OK);
    EXPECT_EQ(opal_prt_lighting_render(lighting_, &frame_, &render_), OPAL_OK);
    expect_rejected(opal_prt_lighting_create_from_asset(backend_, asset, nullptr, &other), OPAL_MESSAGE_INVALID_HANDLE,
                    "asset");
    EXPECT_EQ(other, nullptr);
}


// Glossy assets: the CPCA block and its lobe become the lighting's glossy path, with the band
// factors 1 (lobe baked in) or opal_prt_glossy_lobe's (lobe applied at run time).
TEST_F(PrtRuntimeBadInput, CreateFromAssetTakesTheGlossyBlock) {
    const std::vector<float> means(4 * 9, 0.05f);  // one cluster: 1 channel x 2^2 rows x 3^2 columns
    const std::vector<uint32_t> ids(4, 0);
    for (uint32_t flags : {uint32_t(OPAL_PRT_GLOSSY_APPLY_LOBE), 0u}) {
        opal_prt_glossy_view glossy;
        std::memset(&glossy, 0, sizeof(glossy));
        glossy.cpca.dimension = 36;
        glossy.cpca.cluster_count = 1;
        glossy.cpca.sample_count = 4;
        glossy.cpca.means = means.data();
        glossy.cpca.cluster_ids = ids.data();
        glossy.light_order = 3;
        glossy.transferred_order = 2;
        glossy.channels = 1;
        glossy.lobe_parameter = 8.0f;
        glossy.flags = flags;
        opal_prt_asset_desc a = tetrahedron_asset_desc();
        a.mesh.albedos = nullptr;
        a.transfer.flags = 0;
        a.glossy = &glossy;
        opal_prt_asset asset = nullptr;
        ASSERT_EQ(opal_prt_asset_create(context_, &a, &asset), OPAL_OK) << opal_get_last_error_message();
        const float specular[3] = {0.5f, 0.4f, 0.3f};
        opal_prt_lighting lighting = nullptr;
        EXPECT_EQ(opal_prt_lighting_create_from_asset(backend_, asset, specular, &lighting), OPAL_OK)
            << "flags " << flags << ": " << opal_get_last_error_message();
        if (lighting) {
            EXPECT_EQ(opal_prt_lighting_set_sh(lighting, 3, light_.data(), 27), OPAL_OK);
            EXPECT_EQ(opal_prt_lighting_render(lighting, &frame_, &render_), OPAL_OK) << opal_get_last_error_message();
            EXPECT_EQ(opal_prt_lighting_destroy(lighting), OPAL_OK);
        }
        // Glossy matrices for order-4 light over order-3 diffuse transfer: one object cannot draw both.
        glossy.light_order = 4;
        glossy.cpca.dimension = 4 * 16;
        const std::vector<float> wide(4 * 16, 0.05f);
        glossy.cpca.means = wide.data();
        opal_prt_asset mismatched = nullptr;
        ASSERT_EQ(opal_prt_asset_create(context_, &a, &mismatched), OPAL_OK) << opal_get_last_error_message();
        EXPECT_EQ(opal_prt_lighting_create_from_asset(backend_, mismatched, nullptr, &lighting), OPAL_ERROR_UNSUPPORTED);
        EXPECT_EQ(lighting, nullptr);
        EXPECT_EQ(opal_prt_asset_destroy(mismatched), OPAL_OK);
        EXPECT_EQ(opal_prt_asset_destroy(asset), OPAL_OK);
    }
}

}  // namespace
