// The headless GL test host: plays a game engine that owns an OpenGL 4.5 core context, its own
// colour and depth textures and its own GL state, with KHR_debug output watching every call
// (Opal's and its own). The context comes from EGL (a GPU, or Mesa's software device when forced)
// or OSMesa (gl_host_context.h); everything here is plain GL and the same on both. Test/tool
// code: it links OSMesa and EGL; libopal does not.
#include "hosts/gl_host_context.h"
#include "hosts/host.h"

#include <opal/opal_gl.h>

#include <GL/glcorearb.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace opal::hosts {
namespace {

// Only what the host itself calls; Opal loads its own table through the backend desc.
#define GL_HOST_FUNCTIONS(X)                                      \
    X(GetError, PFNGLGETERRORPROC)                                \
    X(GetString, PFNGLGETSTRINGPROC)                              \
    X(GetIntegerv, PFNGLGETINTEGERVPROC)                          \
    X(Enable, PFNGLENABLEPROC)                                    \
    X(DebugMessageCallback, PFNGLDEBUGMESSAGECALLBACKPROC)        \
    X(DebugMessageControl, PFNGLDEBUGMESSAGECONTROLPROC)          \
    X(CreateTextures, PFNGLCREATETEXTURESPROC)                    \
    X(DeleteTextures, PFNGLDELETETEXTURESPROC)                    \
    X(TextureStorage2D, PFNGLTEXTURESTORAGE2DPROC)                \
    X(TextureSubImage2D, PFNGLTEXTURESUBIMAGE2DPROC)              \
    X(TextureStorage3D, PFNGLTEXTURESTORAGE3DPROC)                \
    X(TextureSubImage3D, PFNGLTEXTURESUBIMAGE3DPROC)              \
    X(ClearTexImage, PFNGLCLEARTEXIMAGEPROC)                      \
    X(GetTextureImage, PFNGLGETTEXTUREIMAGEPROC)                  \
    X(BindBuffer, PFNGLBINDBUFFERPROC)                            \
    X(CreateBuffers, PFNGLCREATEBUFFERSPROC)                      \
    X(NamedBufferStorage, PFNGLNAMEDBUFFERSTORAGEPROC)            \
    X(DeleteBuffers, PFNGLDELETEBUFFERSPROC)                      \
    X(PixelStorei, PFNGLPIXELSTOREIPROC)                          \
    X(Finish, PFNGLFINISHPROC)                 \
    X(Flush, PFNGLFLUSHPROC)

struct HostGl {
#define GL_HOST_DECLARE(name, type) type name = nullptr;
    GL_HOST_FUNCTIONS(GL_HOST_DECLARE)
#undef GL_HOST_DECLARE
};

// 24-bit unsigned-normalised depth in the high bits, stencil 0 (GL_UNSIGNED_INT_24_8).
uint32_t pack_depth24_stencil8(float depth) {
    const double clamped = depth < 0.0f ? 0.0 : depth > 1.0f ? 1.0 : double(depth);
    return static_cast<uint32_t>(clamped * 16777215.0 + 0.5) << 8;
}

class GlHost final : public Host {
public:
    explicit GlHost(std::unique_ptr<GlContext> context) : context_(std::move(context)) {}
    ~GlHost() override { destroy(); }

    bool initialize();

    opal_backend_type type() const override { return OPAL_BACKEND_TYPE_GL; }
    std::string description() const override { return "GL " + version_ + " / " + renderer_ + " / " + context_->origin(); }

    opal_result create_backend(opal_context context, opal_backend* out) override {
        opal_gl_backend_desc desc;
        const opal_result result = opal_gl_backend_desc_defaults(&desc);
        if (result != OPAL_OK) return result;
        fill_backend_desc(&desc);
        return opal_backend_create_gl(context, &desc, out);
    }

    void fill_backend_desc(opal_gl_backend_desc* desc) const {
        desc->get_proc_address = context_->loader();
        desc->user_data = context_->loader_user_data();
    }

    bool create_targets(uint32_t width, uint32_t height, ColorFormat color, DepthFormat depth) override;
    bool clear_targets(const float color[4], float depth) override;
    bool write_depth(const std::vector<float>& depth) override;
    const void* begin_frame() override;
    // Waits for the frame like the Vulkan host's submit-and-wait, so both end a frame alike.
    bool end_frame() override {
        gl_.Finish();
        return check("end_frame");
    }
    // GL orders the context's work itself: a slot is only another pair of targets.
    bool set_slot_count(uint32_t count) override {
        if (count == 0 || count > kMaxSlots || count < slot_count()) return fail("set_slot_count: 1..3, only added");
        slots_[current_slot_] = {color_, depth_, width_, height_, depth_format_};
        slots_.resize(count);
        return true;
    }
    uint32_t slot_count() const override { return uint32_t(slots_.size()); }
    bool select_slot(uint32_t slot) override {
        if (slot >= slot_count()) return fail("select_slot: no such slot");
        slots_[current_slot_] = {color_, depth_, width_, height_, depth_format_};
        current_slot_ = slot;
        const Slot& next = slots_[slot];
        color_ = next.color;
        depth_ = next.depth;
        width_ = next.width;
        height_ = next.height;
        depth_format_ = next.depth_format;
        return true;
    }
    bool end_frame_async() override {
        gl_.Flush();
        return check("end_frame_async");
    }
    const void* other_slot_targets(uint32_t slot) override {
        if (slot >= slot_count() || slot == current_slot_ || !slots_[slot].color) {
            fail("other_slot_targets: another slot with targets is needed");
            return nullptr;
        }
        const Slot& other = slots_[slot];
        other_targets_ = {};
        other_targets_.header.type = OPAL_STRUCTURE_TYPE_GL_FRAME_TARGETS;
        other_targets_.header.size = sizeof(other_targets_);
        other_targets_.color_texture = other.color;
        other_targets_.depth_texture = other.depth;
        other_targets_.width = other.width;
        other_targets_.height = other.height;
        return &other_targets_;
    }
    bool read_color(std::vector<float>* rgba) override;
    bool read_depth(std::vector<float>* depth) override;

    uint64_t create_geometry_buffer(const void* data, size_t size) override {
        GLuint name = 0;
        gl_.CreateBuffers(1, &name);
        gl_.NamedBufferStorage(name, GLsizeiptr(size), data, 0);
        if (!check("create_geometry_buffer")) {
            gl_.DeleteBuffers(1, &name);
            return 0;
        }
        buffers_.push_back(name);
        return name;
    }
    void destroy_geometry_buffer(uint64_t handle) override {
        for (size_t i = 0; i < buffers_.size(); ++i)
            if (buffers_[i] == handle) {
                gl_.DeleteBuffers(1, &buffers_[i]);
                buffers_.erase(buffers_.begin() + long(i));
                return;
            }
    }

    HostTexture create_texture_3d(uint32_t width, uint32_t height, uint32_t depth, VolumeFormat format,
                                  const float* texels, bool flat) override;
    void destroy_texture_3d(const HostTexture& texture) override {
        for (size_t i = 0; i < textures_.size(); ++i)
            if (textures_[i] == texture.gl_texture) {
                gl_.DeleteTextures(1, &textures_[i]);
                textures_.erase(textures_.begin() + long(i));
                return;
            }
    }


private:
    static void APIENTRY on_message(GLenum, GLenum type, GLuint, GLenum severity, GLsizei length, const GLchar* message,
                                      const void* user) {
        // Errors and high-severity messages fail tests; performance notes and the like do not.
        if (type != GL_DEBUG_TYPE_ERROR && severity != GL_DEBUG_SEVERITY_HIGH) return;
        auto* host = static_cast<GlHost*>(const_cast<void*>(user));
        host->record_debug_message("", message, length >= 0 ? size_t(length) : std::strlen(message));
    }

    bool fail(const std::string& message) {
        error_ = message;
        return false;
    }
    // The host's own glGetError check after its work.
    bool check(const char* what) {
        const GLenum error = gl_.GetError();
        if (error == GL_NO_ERROR) return true;
        char text[160];
        std::snprintf(text, sizeof(text), "%s raised GL error 0x%04X", what, error);
        return fail(text);
    }
    // Pixel transfer state the host's reads and writes rely on (an engine sets what it needs).
    void reset_pixel_store() {
        gl_.BindBuffer(GL_PIXEL_PACK_BUFFER, 0);
        gl_.BindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
        const GLenum zero[] = {GL_PACK_ROW_LENGTH,   GL_PACK_IMAGE_HEIGHT,   GL_PACK_SKIP_PIXELS,   GL_PACK_SKIP_ROWS,
                               GL_PACK_SKIP_IMAGES,  GL_PACK_SWAP_BYTES,     GL_PACK_LSB_FIRST,     GL_UNPACK_ROW_LENGTH,
                               GL_UNPACK_IMAGE_HEIGHT, GL_UNPACK_SKIP_PIXELS, GL_UNPACK_SKIP_ROWS, GL_UNPACK_SKIP_IMAGES,
                               GL_UNPACK_SWAP_BYTES, GL_UNPACK_LSB_FIRST};
        for (GLenum pname : zero) gl_.PixelStorei(pname, 0);
        gl_.PixelStorei(GL_PACK_ALIGNMENT, 4);
        gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    }
    void destroy_targets() {
        if (color_) gl_.DeleteTextures(1, &color_);
        if (depth_) gl_.DeleteTextures(1, &depth_);
        color_ = depth_ = 0;
    }
    // The context itself goes with context_, after this.
    void destroy() {
        if (gl_.DeleteTextures) {
            slots_[current_slot_] = {color_, depth_, width_, height_, depth_format_};
            for (Slot& slot : slots_) {
                color_ = slot.color;
                depth_ = slot.depth;
                destroy_targets();
            }
        }
        if (gl_.DeleteBuffers && !buffers_.empty()) gl_.DeleteBuffers(GLsizei(buffers_.size()), buffers_.data());
        buffers_.clear();
        if (gl_.DeleteTextures && !textures_.empty()) gl_.DeleteTextures(GLsizei(textures_.size()), textures_.data());
        textures_.clear();
    }

    std::unique_ptr<GlContext> context_;  // current on this thread from creation on
    HostGl gl_;
    std::string version_, renderer_;
    GLuint color_ = 0, depth_ = 0;
    DepthFormat depth_format_ = DepthFormat::Depth32F;
    struct Slot {
        GLuint color = 0, depth = 0;
        uint32_t width = 0, height = 0;
        DepthFormat depth_format = DepthFormat::Depth32F;
    };
    std::vector<Slot> slots_ = std::vector<Slot>(1);
    uint32_t current_slot_ = 0;
    opal_gl_frame_targets targets_ = {};
    opal_gl_frame_targets other_targets_ = {};  // other_slot_targets'

    std::vector<GLuint> buffers_;  // create_geometry_buffer's
    std::vector<GLuint> textures_;  // create_texture_3d's

};

HostTexture GlHost::create_texture_3d(uint32_t width, uint32_t height, uint32_t depth, VolumeFormat format,
                                      const float* texels, bool flat) {
    HostTexture result;
    if (width == 0 || height == 0 || depth == 0 || (flat && depth != 1) || !texels) {
        fail("create_texture_3d: zero size, a flat texture with depth > 1, or no texels");
        return result;
    }
    GLenum internal_format = GL_RGBA32F, client_format = GL_RGBA, client_type = GL_FLOAT;
    switch (format) {
        case VolumeFormat::R16F: internal_format = GL_R16F, client_format = GL_RED, client_type = GL_HALF_FLOAT; break;
        case VolumeFormat::R32F: internal_format = GL_R32F, client_format = GL_RED, client_type = GL_FLOAT; break;
        case VolumeFormat::RGBA16F: internal_format = GL_RGBA16F, client_format = GL_RGBA, client_type = GL_HALF_FLOAT; break;
        case VolumeFormat::RGBA32F: break;
        case VolumeFormat::R32UI:
            internal_format = GL_R32UI, client_format = GL_RED_INTEGER, client_type = GL_UNSIGNED_INT;
            break;
    }
    const std::vector<unsigned char> bytes = volume_texel_bytes(format, texels, size_t(width) * height * depth);
    GLuint name = 0;
    gl_.CreateTextures(flat ? GL_TEXTURE_2D : GL_TEXTURE_3D, 1, &name);
    // The upload reads client memory with tightly packed rows (R16F rows need not be 4-byte
    // aligned); the host's own unpack state comes back afterwards.
    GLint alignment = 4, unpack_buffer = 0;
    gl_.GetIntegerv(GL_UNPACK_ALIGNMENT, &alignment);
    gl_.GetIntegerv(GL_PIXEL_UNPACK_BUFFER_BINDING, &unpack_buffer);
    gl_.BindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (flat) {
        gl_.TextureStorage2D(name, 1, internal_format, GLsizei(width), GLsizei(height));
        gl_.TextureSubImage2D(name, 0, 0, 0, GLsizei(width), GLsizei(height), client_format, client_type, bytes.data());
    } else {
        gl_.TextureStorage3D(name, 1, internal_format, GLsizei(width), GLsizei(height), GLsizei(depth));
        gl_.TextureSubImage3D(name, 0, 0, 0, 0, GLsizei(width), GLsizei(height), GLsizei(depth), client_format,
                              client_type, bytes.data());
    }
    gl_.PixelStorei(GL_UNPACK_ALIGNMENT, alignment);
    gl_.BindBuffer(GL_PIXEL_UNPACK_BUFFER, GLuint(unpack_buffer));
    if (!check("create_texture_3d")) {
        gl_.DeleteTextures(1, &name);
        return result;
    }
    textures_.push_back(name);
    result.gl_texture = name;
    result.width = width;
    result.height = height;
    result.depth = depth;
    return result;
}

bool GlHost::initialize() {
    const opal_gl_get_proc_address load = context_->loader();
    void* const user_data = context_->loader_user_data();
#define GL_HOST_LOAD(name, type)                                                          \
    gl_.name = reinterpret_cast<type>(load("gl" #name, user_data));                       \
    if (!gl_.name) return fail(context_->origin() + ": the loader returned NULL for gl" #name);
    GL_HOST_FUNCTIONS(GL_HOST_LOAD)
#undef GL_HOST_LOAD
    const GLubyte* version = gl_.GetString(GL_VERSION);
    const GLubyte* renderer = gl_.GetString(GL_RENDERER);
    if (!version || !renderer) return fail("glGetString returned NULL on the new context");
    version_ = reinterpret_cast<const char*>(version);
    renderer_ = reinterpret_cast<const char*>(renderer);
    GLint major = 0, minor = 0;
    gl_.GetIntegerv(GL_MAJOR_VERSION, &major);
    gl_.GetIntegerv(GL_MINOR_VERSION, &minor);
    if (major < 4 || (major == 4 && minor < 5)) return fail(context_->origin() + " gave GL " + version_ + ", not 4.5");
    gl_.Enable(GL_DEBUG_OUTPUT);
    gl_.Enable(GL_DEBUG_OUTPUT_SYNCHRONOUS);  // messages arrive inside the call that caused them
    gl_.DebugMessageCallback(on_message, this);
    gl_.DebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DONT_CARE, 0, nullptr, GL_TRUE);
    return check("enabling debug output");
}

bool GlHost::create_targets(uint32_t width, uint32_t height, ColorFormat color, DepthFormat depth) {
    if (width == 0 || height == 0) return fail("create_targets: zero size");
    destroy_targets();
    const GLenum color_format = color == ColorFormat::RGBA8 ? GL_RGBA8 : color == ColorFormat::RGBA16F ? GL_RGBA16F : GL_RGBA32F;
    const GLenum depth_format = depth == DepthFormat::Depth32F ? GL_DEPTH_COMPONENT32F : GL_DEPTH24_STENCIL8;
    gl_.CreateTextures(GL_TEXTURE_2D, 1, &color_);
    gl_.TextureStorage2D(color_, 1, color_format, GLsizei(width), GLsizei(height));
    gl_.CreateTextures(GL_TEXTURE_2D, 1, &depth_);
    gl_.TextureStorage2D(depth_, 1, depth_format, GLsizei(width), GLsizei(height));
    width_ = width;
    height_ = height;
    depth_format_ = depth;
    return check("creating the host targets");
}

bool GlHost::clear_targets(const float color[4], float depth) {
    if (!color_) return fail("clear_targets before create_targets");
    // glClearTexImage ignores masks and scissor, so no other host state matters here.
    gl_.ClearTexImage(color_, 0, GL_RGBA, GL_FLOAT, color);
    if (depth_format_ == DepthFormat::Depth32F) {
        gl_.ClearTexImage(depth_, 0, GL_DEPTH_COMPONENT, GL_FLOAT, &depth);
    } else {
        const uint32_t packed = pack_depth24_stencil8(depth);
        gl_.ClearTexImage(depth_, 0, GL_DEPTH_STENCIL, GL_UNSIGNED_INT_24_8, &packed);
    }
    return check("clear_targets (glClearTexImage)");
}

bool GlHost::write_depth(const std::vector<float>& depth) {
    if (!depth_) return fail("write_depth before create_targets");
    if (depth.size() != size_t(width_) * height_) return fail("write_depth: wrong value count");
    reset_pixel_store();
    if (depth_format_ == DepthFormat::Depth32F) {
        gl_.TextureSubImage2D(depth_, 0, 0, 0, GLsizei(width_), GLsizei(height_), GL_DEPTH_COMPONENT, GL_FLOAT, depth.data());
    } else {
        std::vector<uint32_t> packed(depth.size());
        for (size_t i = 0; i < depth.size(); ++i) packed[i] = pack_depth24_stencil8(depth[i]);
        gl_.TextureSubImage2D(depth_, 0, 0, 0, GLsizei(width_), GLsizei(height_), GL_DEPTH_STENCIL, GL_UNSIGNED_INT_24_8,
                              packed.data());
    }
    return check("write_depth (glTextureSubImage2D)");
}

const void* GlHost::begin_frame() {
    targets_ = {};
    targets_.header.type = OPAL_STRUCTURE_TYPE_GL_FRAME_TARGETS;
    targets_.header.size = sizeof(targets_);
    targets_.color_texture = color_;
    targets_.depth_texture = depth_;
    targets_.width = width_;
    targets_.height = height_;
    return &targets_;
}

bool GlHost::read_color(std::vector<float>* rgba) {
    if (!color_) return fail("read_color before create_targets");
    rgba->assign(size_t(width_) * height_ * 4, 0.0f);
    reset_pixel_store();
    // GL row 0 is the bottom row, which is the Host contract's row 0 (NDC y = -1).
    gl_.GetTextureImage(color_, 0, GL_RGBA, GL_FLOAT, GLsizei(rgba->size() * sizeof(float)), rgba->data());
    return check("read_color (glGetTextureImage)");
}

bool GlHost::read_depth(std::vector<float>* depth) {
    if (!depth_) return fail("read_depth before create_targets");
    depth->assign(size_t(width_) * height_, 0.0f);
    reset_pixel_store();
    gl_.GetTextureImage(depth_, 0, GL_DEPTH_COMPONENT, GL_FLOAT, GLsizei(depth->size() * sizeof(float)), depth->data());
    return check("read_depth (glGetTextureImage)");
}

}  // namespace

bool gl_host_backend_desc(Host& host, opal_gl_backend_desc* desc) {
    auto* gl = dynamic_cast<GlHost*>(&host);
    if (!gl) return false;
    *desc = {};
    desc->header.type = OPAL_STRUCTURE_TYPE_GL_BACKEND_DESC;
    desc->header.size = sizeof(*desc);
    gl->fill_backend_desc(desc);
    return true;
}

namespace {

// A host on `context`, or nullptr with *error set when the GL side does not come up.
std::unique_ptr<Host> host_on(std::unique_ptr<GlContext> context, std::string* error) {
    auto host = std::make_unique<GlHost>(std::move(context));
    if (host->initialize()) return host;
    *error = host->error();
    return nullptr;
}

}  // namespace

// OPAL_GL_HOST=egl|osmesa forces one kind (and fails when it fails); by default a hardware EGL
// device, else OSMesa.
std::unique_ptr<Host> create_gl_host(std::string* error) {
    const char* forced = std::getenv("OPAL_GL_HOST");
    const std::string choice = forced ? forced : "";
    std::string why;
    std::unique_ptr<Host> host;
    if (choice == "egl") {
        if (auto context = create_egl_context(false, &why)) host = host_on(std::move(context), &why);
        if (!host && error) *error = "GL host (OPAL_GL_HOST=egl): " + why;
    } else if (choice == "osmesa") {
        if (auto context = create_osmesa_context(&why)) host = host_on(std::move(context), &why);
        if (!host && error) *error = "GL host (OPAL_GL_HOST=osmesa): " + why;
    } else if (choice.empty()) {
        std::string egl_why;
        if (auto context = create_egl_context(true, &egl_why)) host = host_on(std::move(context), &egl_why);
        if (!host) {
            if (auto context = create_osmesa_context(&why)) host = host_on(std::move(context), &why);
        }
        if (!host && error) *error = "GL host: no EGL GPU (" + egl_why + ") and OSMesa failed: " + why;
    } else if (error) {
        *error = "GL host: OPAL_GL_HOST must be \"egl\" or \"osmesa\", not \"" + choice + "\"";
    }
    return host;
}

}  // namespace opal::hosts
