// The real data of tools/data/fetch.sh (the Stanford bunny, the Poly Haven HDR maps and the
// Draco-compressed glTF models of @pmndrs/assets) through the tools' loaders. Skipped when the
// data has not been fetched (`tools/data/fetch.sh`; `./opal.sh demo` runs it): CI without the
// network still passes. Prints what it loaded (sizes, counts) for the record.
#include "common/exr_io.h"
#include "common/mesh_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace {

std::filesystem::path data_dir() {
    if (const char* dir = std::getenv("OPAL_DATA_DIR")) return dir;
    return OPAL_DEFAULT_DATA_DIR;
}

}  // namespace

TEST(ToolRealData, StanfordBunnyObj) {
    const std::filesystem::path path = data_dir() / "bunny.obj";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not fetched (tools/data/fetch.sh)";
    opal::tools::Mesh mesh;
    std::string error;
    ASSERT_TRUE(opal::tools::load_mesh(path.string(), &mesh, &error)) << error;
    std::printf("%s: %u vertices, %u triangles\n", path.c_str(), mesh.vertex_count(), mesh.triangle_count());
    EXPECT_EQ(mesh.vertex_count(), 1839u);  // bunny@1.0.1's positions and cells
    EXPECT_EQ(mesh.triangle_count(), 3674u);
    EXPECT_EQ(mesh.computed_normal_count, mesh.vertex_count());
}

TEST(ToolRealData, DracoCompressedGlbModels) {
    const std::filesystem::path dir = data_dir() / "models";
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " not fetched (tools/data/fetch.sh)";
    for (const char* name : {"bunny.glb", "suzi.glb", "pmndrs.glb"}) {
        opal::tools::Mesh mesh;
        std::string error;
        ASSERT_TRUE(opal::tools::load_mesh((dir / name).string(), &mesh, &error)) << error;
        std::printf("%s: %u vertices, %u triangles, %u of %u primitives Draco-compressed\n", name,
                    mesh.vertex_count(), mesh.triangle_count(), mesh.draco_primitive_count, mesh.primitive_count);
        EXPECT_GT(mesh.triangle_count(), 1000u);
        EXPECT_EQ(mesh.draco_primitive_count, mesh.primitive_count);  // gltf-transform compressed them all
        for (float n : mesh.normals) ASSERT_TRUE(std::isfinite(n));
    }
}

TEST(ToolRealData, PolyHavenHdrMaps) {
    const std::filesystem::path dir = data_dir() / "hdri";
    if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " not fetched (tools/data/fetch.sh)";
    int count = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (entry.path().extension() != ".exr") continue;
        opal::tools::HdrImage image;
        std::string error;
        ASSERT_TRUE(opal::tools::load_exr(entry.path().string(), &image, &error)) << error;
        double sum = 0, peak = 0;
        for (float v : image.rgb) sum += v, peak = std::max(peak, double(v));
        std::printf("%s: %u x %u, mean %.3f, max %.1f, %llu non-finite\n", entry.path().filename().c_str(),
                    image.width, image.height, sum / double(image.rgb.size()), peak,
                    (unsigned long long)image.non_finite_texels);
        EXPECT_EQ(image.width, 2 * image.height);  // equirectangular
        EXPECT_GT(sum, 0.0);
        ++count;
    }
    EXPECT_EQ(count, 18);
}
