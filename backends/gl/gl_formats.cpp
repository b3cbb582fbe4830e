#include "backends/gl/gl_formats.h"

namespace opal::backends::gl {

bool gl_format(rhi::Format format, GlFormat* out) {
    using rhi::Format;
    switch (format) {
        case Format::RGBA8Unorm: *out = {GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, GL_RGBA8}; return true;
        case Format::RGBA8Srgb: *out = {GL_SRGB8_ALPHA8, GL_RGBA, GL_UNSIGNED_BYTE, 0}; return true;
        // GL has no BGRA internal format: the texels are stored as RGBA and GL_BGRA swaps the
        // channels on the way in and out, which gives the same memory image as a BGRA texture.
        case Format::BGRA8Unorm: *out = {GL_RGBA8, GL_BGRA, GL_UNSIGNED_BYTE, 0}; return true;
        case Format::BGRA8Srgb: *out = {GL_SRGB8_ALPHA8, GL_BGRA, GL_UNSIGNED_BYTE, 0}; return true;
        case Format::RGBA16Float: *out = {GL_RGBA16F, GL_RGBA, GL_HALF_FLOAT, GL_RGBA16F}; return true;
        case Format::RGBA32Float: *out = {GL_RGBA32F, GL_RGBA, GL_FLOAT, GL_RGBA32F}; return true;
        case Format::R32Float: *out = {GL_R32F, GL_RED, GL_FLOAT, GL_R32F}; return true;
        case Format::Depth16: *out = {GL_DEPTH_COMPONENT16, GL_DEPTH_COMPONENT, GL_FLOAT, 0}; return true;
        case Format::Depth24Stencil8: *out = {GL_DEPTH24_STENCIL8, GL_DEPTH_COMPONENT, GL_FLOAT, 0}; return true;
        case Format::Depth32Float: *out = {GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT, 0}; return true;
        case Format::Depth32FloatStencil8: *out = {GL_DEPTH32F_STENCIL8, GL_DEPTH_COMPONENT, GL_FLOAT, 0}; return true;
        case Format::Undefined: break;
    }
    return false;
}

bool host_color_format(GLenum internal_format, rhi::Format* out) {
    switch (internal_format) {
        case GL_RGBA8: *out = rhi::Format::RGBA8Unorm; return true;
        case GL_SRGB8_ALPHA8: *out = rhi::Format::RGBA8Srgb; return true;
        case GL_RGBA16F: *out = rhi::Format::RGBA16Float; return true;
        case GL_RGBA32F: *out = rhi::Format::RGBA32Float; return true;
        default: return false;
    }
}

bool host_depth_format(GLenum internal_format, rhi::Format* out) {
    switch (internal_format) {
        case GL_DEPTH_COMPONENT16: *out = rhi::Format::Depth16; return true;
        // The RHI has no stencil-less 24-bit depth format. GL pipelines do not depend on the
        // depth format and Opal never touches stencil, so the 24-bit format of the same
        // precision stands in; reads return the same floats.
        case GL_DEPTH_COMPONENT24: *out = rhi::Format::Depth24Stencil8; return true;
        case GL_DEPTH_COMPONENT32F: *out = rhi::Format::Depth32Float; return true;
        case GL_DEPTH24_STENCIL8: *out = rhi::Format::Depth24Stencil8; return true;
        case GL_DEPTH32F_STENCIL8: *out = rhi::Format::Depth32FloatStencil8; return true;
        default: return false;
    }
}

const char* gl_internal_format_name(GLenum internal_format) {
    switch (internal_format) {
        case GL_RGBA8: return "GL_RGBA8";
        case GL_SRGB8_ALPHA8: return "GL_SRGB8_ALPHA8";
        case GL_RGBA16F: return "GL_RGBA16F";
        case GL_RGBA32F: return "GL_RGBA32F";
        case GL_R32F: return "GL_R32F";
        case GL_RGB8: return "GL_RGB8";
        case GL_RGBA: return "GL_RGBA";
        case GL_R8: return "GL_R8";
        case GL_RG16F: return "GL_RG16F";
        case GL_R11F_G11F_B10F: return "GL_R11F_G11F_B10F";
        case GL_RGB10_A2: return "GL_RGB10_A2";
        case GL_DEPTH_COMPONENT16: return "GL_DEPTH_COMPONENT16";
        case GL_DEPTH_COMPONENT24: return "GL_DEPTH_COMPONENT24";
        case GL_DEPTH_COMPONENT32F: return "GL_DEPTH_COMPONENT32F";
        case GL_DEPTH24_STENCIL8: return "GL_DEPTH24_STENCIL8";
        case GL_DEPTH32F_STENCIL8: return "GL_DEPTH32F_STENCIL8";
        default: return "unknown";
    }
}

}  // namespace opal::backends::gl
