// The GL entry points the backend uses, loaded through the host's get_proc_address.
//
// libopal must not link libGL (hosts bring their own loader: GLX, EGL, WGL, OSMesa, SDL...), so
// every call goes through this table. GL_GLEXT_PROTOTYPES stays undefined: glcorearb.h then only
// declares the PFNGL*PROC types, and a direct call to a gl* symbol fails to link.
#pragma once

#include "core/result.h"

#include <opal/opal_gl.h>

#include <GL/glcorearb.h>

namespace opal::core { class Context; }

namespace opal::backends::gl {

// X(Name, PFN type): the member is gl.Name, loaded from "gl" #Name. Every entry is required.
#define OPAL_GL_FUNCTIONS(X)                                                              \
    /* queries and errors */                                                               \
    X(GetError, PFNGLGETERRORPROC)                                                         \
    X(GetString, PFNGLGETSTRINGPROC)                                                       \
    X(GetIntegerv, PFNGLGETINTEGERVPROC)                                                   \
    X(GetIntegeri_v, PFNGLGETINTEGERI_VPROC)                                               \
    X(GetInteger64i_v, PFNGLGETINTEGER64I_VPROC)                                           \
    X(GetFloatv, PFNGLGETFLOATVPROC)                                                       \
    X(GetFloati_v, PFNGLGETFLOATI_VPROC)                                                   \
    X(GetDoublev, PFNGLGETDOUBLEVPROC)                                                     \
    X(GetDoublei_v, PFNGLGETDOUBLEI_VPROC)                                                 \
    X(GetBooleani_v, PFNGLGETBOOLEANI_VPROC)                                               \
    X(IsEnabled, PFNGLISENABLEDPROC)                                                       \
    X(IsEnabledi, PFNGLISENABLEDIPROC)                                                     \
    X(Finish, PFNGLFINISHPROC)                                                             \
    X(ObjectLabel, PFNGLOBJECTLABELPROC)                                                   \
    /* buffers */                                                                          \
    X(CreateBuffers, PFNGLCREATEBUFFERSPROC)                                               \
    X(DeleteBuffers, PFNGLDELETEBUFFERSPROC)                                               \
    X(IsBuffer, PFNGLISBUFFERPROC)                                                         \
    X(GetNamedBufferParameteri64v, PFNGLGETNAMEDBUFFERPARAMETERI64VPROC)                   \
    X(NamedBufferStorage, PFNGLNAMEDBUFFERSTORAGEPROC)                                     \
    X(NamedBufferSubData, PFNGLNAMEDBUFFERSUBDATAPROC)                                     \
    X(GetNamedBufferSubData, PFNGLGETNAMEDBUFFERSUBDATAPROC)                               \
    X(BindBuffer, PFNGLBINDBUFFERPROC)                                                     \
    X(BindBufferBase, PFNGLBINDBUFFERBASEPROC)                                             \
    X(BindBufferRange, PFNGLBINDBUFFERRANGEPROC)                                           \
    /* textures and samplers */                                                            \
    X(CreateTextures, PFNGLCREATETEXTURESPROC)                                             \
    X(GenTextures, PFNGLGENTEXTURESPROC)                                                   \
    X(TextureView, PFNGLTEXTUREVIEWPROC)                                                   \
    X(DeleteTextures, PFNGLDELETETEXTURESPROC)                                             \
    X(IsTexture, PFNGLISTEXTUREPROC)                                                       \
    X(TextureStorage2D, PFNGLTEXTURESTORAGE2DPROC)                                         \
    X(TextureStorage3D, PFNGLTEXTURESTORAGE3DPROC)                                         \
    X(TextureSubImage2D, PFNGLTEXTURESUBIMAGE2DPROC)                                       \
    X(TextureSubImage3D, PFNGLTEXTURESUBIMAGE3DPROC)                                       \
    X(GetTextureImage, PFNGLGETTEXTUREIMAGEPROC)                                           \
    X(GetTextureSubImage, PFNGLGETTEXTURESUBIMAGEPROC)                                     \
    X(CopyImageSubData, PFNGLCOPYIMAGESUBDATAPROC)                                         \
    X(GenerateTextureMipmap, PFNGLGENERATETEXTUREMIPMAPPROC)                               \
    X(GetTextureParameteriv, PFNGLGETTEXTUREPARAMETERIVPROC)                               \
    X(GetTextureLevelParameteriv, PFNGLGETTEXTURELEVELPARAMETERIVPROC)                     \
    X(BindTextureUnit, PFNGLBINDTEXTUREUNITPROC)                                           \
    X(BindTexture, PFNGLBINDTEXTUREPROC)                                                   \
    X(ActiveTexture, PFNGLACTIVETEXTUREPROC)                                               \
    X(BindImageTexture, PFNGLBINDIMAGETEXTUREPROC)                                         \
    X(CreateSamplers, PFNGLCREATESAMPLERSPROC)                                             \
    X(DeleteSamplers, PFNGLDELETESAMPLERSPROC)                                             \
    X(SamplerParameteri, PFNGLSAMPLERPARAMETERIPROC)                                       \
    X(BindSampler, PFNGLBINDSAMPLERPROC)                                                   \
    /* shaders */                                                                          \
    X(CreateShader, PFNGLCREATESHADERPROC)                                                 \
    X(ShaderSource, PFNGLSHADERSOURCEPROC)                                                 \
    X(CompileShader, PFNGLCOMPILESHADERPROC)                                               \
    X(GetShaderiv, PFNGLGETSHADERIVPROC)                                                   \
    X(GetShaderInfoLog, PFNGLGETSHADERINFOLOGPROC)                                         \
    X(DeleteShader, PFNGLDELETESHADERPROC)                                                 \
    X(CreateProgram, PFNGLCREATEPROGRAMPROC)                                               \
    X(AttachShader, PFNGLATTACHSHADERPROC)                                                 \
    X(DetachShader, PFNGLDETACHSHADERPROC)                                                 \
    X(LinkProgram, PFNGLLINKPROGRAMPROC)                                                   \
    X(GetProgramiv, PFNGLGETPROGRAMIVPROC)                                                 \
    X(GetProgramInfoLog, PFNGLGETPROGRAMINFOLOGPROC)                                       \
    X(DeleteProgram, PFNGLDELETEPROGRAMPROC)                                               \
    X(UseProgram, PFNGLUSEPROGRAMPROC)                                                     \
    /* vertex arrays */                                                                    \
    X(CreateVertexArrays, PFNGLCREATEVERTEXARRAYSPROC)                                     \
    X(DeleteVertexArrays, PFNGLDELETEVERTEXARRAYSPROC)                                     \
    X(BindVertexArray, PFNGLBINDVERTEXARRAYPROC)                                           \
    X(EnableVertexArrayAttrib, PFNGLENABLEVERTEXARRAYATTRIBPROC)                           \
    X(VertexArrayAttribFormat, PFNGLVERTEXARRAYATTRIBFORMATPROC)                           \
    X(VertexArrayAttribBinding, PFNGLVERTEXARRAYATTRIBBINDINGPROC)                         \
    X(VertexArrayBindingDivisor, PFNGLVERTEXARRAYBINDINGDIVISORPROC)                       \
    X(VertexArrayVertexBuffer, PFNGLVERTEXARRAYVERTEXBUFFERPROC)                           \
    X(VertexArrayElementBuffer, PFNGLVERTEXARRAYELEMENTBUFFERPROC)                         \
    /* framebuffers */                                                                     \
    X(CreateFramebuffers, PFNGLCREATEFRAMEBUFFERSPROC)                                     \
    X(DeleteFramebuffers, PFNGLDELETEFRAMEBUFFERSPROC)                                     \
    X(BindFramebuffer, PFNGLBINDFRAMEBUFFERPROC)                                           \
    X(NamedFramebufferTexture, PFNGLNAMEDFRAMEBUFFERTEXTUREPROC)                           \
    X(NamedFramebufferTextureLayer, PFNGLNAMEDFRAMEBUFFERTEXTURELAYERPROC)                 \
    X(NamedFramebufferDrawBuffers, PFNGLNAMEDFRAMEBUFFERDRAWBUFFERSPROC)                   \
    X(NamedFramebufferReadBuffer, PFNGLNAMEDFRAMEBUFFERREADBUFFERPROC)                     \
    X(CheckNamedFramebufferStatus, PFNGLCHECKNAMEDFRAMEBUFFERSTATUSPROC)                   \
    X(ClearNamedFramebufferfv, PFNGLCLEARNAMEDFRAMEBUFFERFVPROC)                           \
    /* drawing and compute */                                                              \
    X(DrawArraysInstancedBaseInstance, PFNGLDRAWARRAYSINSTANCEDBASEINSTANCEPROC)           \
    X(DrawElementsInstancedBaseVertexBaseInstance, PFNGLDRAWELEMENTSINSTANCEDBASEVERTEXBASEINSTANCEPROC) \
    X(DispatchCompute, PFNGLDISPATCHCOMPUTEPROC)                                           \
    X(MemoryBarrier, PFNGLMEMORYBARRIERPROC)                                               \
    /* fixed-function state (set by Opal's passes and by the state restore) */            \
    X(Enable, PFNGLENABLEPROC)                                                             \
    X(Disable, PFNGLDISABLEPROC)                                                           \
    X(Enablei, PFNGLENABLEIPROC)                                                           \
    X(Disablei, PFNGLDISABLEIPROC)                                                         \
    X(ViewportIndexedf, PFNGLVIEWPORTINDEXEDFPROC)                                         \
    X(DepthRangeIndexed, PFNGLDEPTHRANGEINDEXEDPROC)                                       \
    X(ScissorIndexed, PFNGLSCISSORINDEXEDPROC)                                             \
    X(ClipControl, PFNGLCLIPCONTROLPROC)                                                   \
    X(BlendFuncSeparatei, PFNGLBLENDFUNCSEPARATEIPROC)                                     \
    X(BlendEquationSeparatei, PFNGLBLENDEQUATIONSEPARATEIPROC)                             \
    X(BlendColor, PFNGLBLENDCOLORPROC)                                                     \
    X(ColorMaski, PFNGLCOLORMASKIPROC)                                                     \
    X(DepthFunc, PFNGLDEPTHFUNCPROC)                                                       \
    X(DepthMask, PFNGLDEPTHMASKPROC)                                                       \
    X(StencilFuncSeparate, PFNGLSTENCILFUNCSEPARATEPROC)                                   \
    X(StencilOpSeparate, PFNGLSTENCILOPSEPARATEPROC)                                       \
    X(StencilMaskSeparate, PFNGLSTENCILMASKSEPARATEPROC)                                   \
    X(CullFace, PFNGLCULLFACEPROC)                                                         \
    X(FrontFace, PFNGLFRONTFACEPROC)                                                       \
    X(PolygonMode, PFNGLPOLYGONMODEPROC)                                                   \
    X(PolygonOffset, PFNGLPOLYGONOFFSETPROC)                                               \
    X(ProvokingVertex, PFNGLPROVOKINGVERTEXPROC)                                           \
    X(PointSize, PFNGLPOINTSIZEPROC)                                                       \
    X(LineWidth, PFNGLLINEWIDTHPROC)                                                       \
    X(ClearColor, PFNGLCLEARCOLORPROC)                                                     \
    X(ClearDepth, PFNGLCLEARDEPTHPROC)                                                     \
    X(ClearStencil, PFNGLCLEARSTENCILPROC)                                                 \
    X(PixelStorei, PFNGLPIXELSTOREIPROC)

struct GlFunctions {
#define OPAL_GL_DECLARE_FUNCTION(name, type) type name = nullptr;
    OPAL_GL_FUNCTIONS(OPAL_GL_DECLARE_FUNCTION)
#undef OPAL_GL_DECLARE_FUNCTION
};

// Loads every entry point of OPAL_GL_FUNCTIONS. A NULL address gives OPAL_ERROR_UNSUPPORTED
// with OPAL_MESSAGE_MISSING_FUNCTION naming the function. `context` may be null (tests).
core::Result load_gl_functions(const core::Context* context, opal_gl_get_proc_address get_proc_address,
                               void* user_data, GlFunctions* out);

// "GL_INVALID_ENUM" etc.; "unknown GL error 0x...." is formatted by the caller when null.
const char* gl_error_name(GLenum error);

}  // namespace opal::backends::gl
