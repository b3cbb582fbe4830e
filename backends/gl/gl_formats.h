// rhi::Format <-> GL internal formats and the client format/type used to move texels.
#pragma once

#include "rhi/rhi.h"

#include <GL/glcorearb.h>

namespace opal::backends::gl {

struct GlFormat {
    GLenum internal_format = 0;  // for glTextureStorage*
    GLenum transfer_format = 0;  // client format of uploads/readbacks (GL_BGRA swizzles BGRA8 in transfer)
    GLenum transfer_type = 0;    // client type; depth formats read back as GL_DEPTH_COMPONENT/GL_FLOAT
    GLenum image_format = 0;     // glBindImageTexture format; 0 when not usable as a storage image
};

// False for Format::Undefined and values outside the enum.
bool gl_format(rhi::Format format, GlFormat* out);

// The RHI format of a host target texture's internal format; false when opal_gl.h does not
// list it as a supported host colour or depth format.
bool host_color_format(GLenum internal_format, rhi::Format* out);
bool host_depth_format(GLenum internal_format, rhi::Format* out);

// "GL_RGBA8" etc. for messages; "unknown" otherwise.
const char* gl_internal_format_name(GLenum internal_format);

}  // namespace opal::backends::gl
