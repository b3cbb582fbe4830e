// OpenEXR loading (see exr_io.h) through the OpenEXR 3 C++ library.
#include "common/exr_io.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>

#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <memory>

namespace opal::tools {
namespace {

// An in-memory IStream for OpenEXR (reads past the end throw, which OpenEXR reports as an error).
class MemoryStream : public Imf::IStream {
public:
    MemoryStream(const char* data, size_t size, const std::string& name)
        : Imf::IStream(name.c_str()), data_(data), size_(size) {}
    bool read(char c[], int n) override {
        if (n < 0 || uint64_t(n) > size_ - position_) throw std::runtime_error("unexpected end of file");
        std::memcpy(c, data_ + position_, size_t(n));
        position_ += uint64_t(n);
        return position_ < size_;
    }
    uint64_t tellg() override { return position_; }
    void seekg(uint64_t pos) override {
        if (pos > size_) throw std::runtime_error("seek past the end of the file");
        position_ = pos;
    }

private:
    const char* data_;
    uint64_t size_, position_ = 0;
};

bool load(Imf::IStream& stream, const std::string& name, HdrImage* image, std::string* error) {
    try {
        Imf::InputFile file(stream);
        const Imath::Box2i window = file.header().dataWindow();
        const int64_t width = int64_t(window.max.x) - window.min.x + 1;
        const int64_t height = int64_t(window.max.y) - window.min.y + 1;
        if (width <= 0 || height <= 0) return *error = name + ": empty data window", false;
        if (width * height > (int64_t(1) << 28))
            return *error = name + ": " + std::to_string(width) + " x " + std::to_string(height) +
                            " pixels is more than 2^28", false;
        const Imf::ChannelList& channels = file.header().channels();
        const bool rgb = channels.findChannel("R") || channels.findChannel("G") || channels.findChannel("B");
        const bool luminance = !rgb && channels.findChannel("Y");
        if (!rgb && !luminance) return *error = name + ": no R, G, B or Y channel", false;
        const char* names[3] = {"R", "G", "B"};
        for (int c = 0; c < 3; ++c) {
            const Imf::Channel* channel = channels.findChannel(luminance ? "Y" : names[c]);
            if (channel && (channel->xSampling != 1 || channel->ySampling != 1))
                return *error = name + ": subsampled channels are not supported", false;
        }
        HdrImage out;
        out.width = uint32_t(width);
        out.height = uint32_t(height);
        out.rgb.assign(size_t(width * height) * 3, 0.0f);
        Imf::FrameBuffer frame;
        for (int c = 0; c < (luminance ? 1 : 3); ++c)
            frame.insert(luminance ? "Y" : names[c],
                         Imf::Slice::Make(Imf::FLOAT, out.rgb.data() + c, window, 3 * sizeof(float),
                                          size_t(width) * 3 * sizeof(float)));
        file.setFrameBuffer(frame);
        file.readPixels(window.min.y, window.max.y);
        for (size_t i = 0; i < out.rgb.size(); i += 3) {
            if (luminance) out.rgb[i + 1] = out.rgb[i + 2] = out.rgb[i];
            bool bad = false;
            for (int c = 0; c < 3; ++c)
                if (!std::isfinite(out.rgb[i + c])) out.rgb[i + c] = 0.0f, bad = true;
            out.non_finite_texels += bad;
        }
        *image = std::move(out);
        return true;
    } catch (const std::bad_alloc&) {
        *error = name + ": out of memory";
    } catch (const std::exception& e) {
        *error = name + ": " + e.what();
    }
    return false;
}

}  // namespace

bool load_exr_from_memory(const void* data, size_t size, const std::string& name, HdrImage* image,
                          std::string* error) {
    if (!image || !error) return false;
    if (!data || size == 0) return *error = name + ": no data", false;
    MemoryStream stream(static_cast<const char*>(data), size, name);
    return load(stream, name, image, error);
}

bool load_exr(const std::string& path, HdrImage* image, std::string* error) {
    if (!image || !error) return false;
    std::ifstream file(path, std::ios::binary);
    if (!file) return *error = "cannot open " + path, false;
    std::vector<char> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    if (bytes.empty()) return *error = path + ": empty file", false;
    return load_exr_from_memory(bytes.data(), bytes.size(), path, image, error);
}

bool write_exr(const std::string& path, const HdrImage& image, std::string* error) {
    if (image.width == 0 || image.height == 0 || image.rgb.size() != size_t(image.width) * image.height * 3)
        return *error = path + ": the image is empty or its size does not match", false;
    try {
        Imf::Header header(int(image.width), int(image.height));
        header.compression() = Imf::NO_COMPRESSION;
        const char* names[3] = {"R", "G", "B"};
        Imf::FrameBuffer frame;
        for (int c = 0; c < 3; ++c) {
            header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
            frame.insert(names[c], Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(image.rgb.data() + c)),
                                              3 * sizeof(float), size_t(image.width) * 3 * sizeof(float)));
        }
        Imf::OutputFile file(path.c_str(), header);
        file.setFrameBuffer(frame);
        file.writePixels(int(image.height));
        return true;
    } catch (const std::exception& e) {
        *error = path + ": " + e.what();
        return false;
    }
}

}  // namespace opal::tools
