// Opal.cs — the idiomatic C# layer over Opal.Native (the generated P/Invoke declarations).
//
// Ownership: OpalContext and OpalBackend own their native objects through SafeHandles
// (OpalContextHandle, OpalBackendHandle) whose ReleaseHandle calls opal_context_destroy /
// opal_backend_destroy, so objects are destroyed exactly once, also from the finalizer thread.
// A backend handle holds a reference on its context handle: a context is never destroyed
// natively before its backends, whatever order Dispose() or the GC runs in. Destroy() is the
// strict variant that mirrors the C ABI and throws when Opal refuses (e.g. live backends).
//
// Errors: every failing call throws OpalException carrying the opal_result, the stable message id
// and the text of opal_get_last_error_message().
//
// Callbacks: the log callback is one static method (a requirement of ahead-of-time runtimes such
// as Mono full-AOT, Xamarin and Unity IL2CPP, which cannot call instance delegates from native
// code); the per-context handler travels through log_user_data as a GCHandle that lives as long
// as the native context.
//
// Threading: as in C, one context and its backends must be used from one thread at a time.

using System;
using System.Runtime.CompilerServices;
using System.Runtime.InteropServices;
using System.Text;
using Opal.Native;

namespace Opal
{
    /// <summary>Marks a static method that native code calls back into. Ahead-of-time compilers
    /// (Mono full-AOT, Xamarin, Unity IL2CPP) look for an attribute of this name in any namespace,
    /// so declaring it here avoids a dependency on their assemblies.</summary>
    [AttributeUsage(AttributeTargets.Method)]
    internal sealed class MonoPInvokeCallbackAttribute : Attribute
    {
        public MonoPInvokeCallbackAttribute(Type delegateType)
        {
            DelegateType = delegateType;
        }

        public Type DelegateType { get; private set; }
    }

    /// <summary>An Opal call failed. Result is the (negative) opal_result; MessageId and
    /// NativeMessage are what opal_get_last_message_id / opal_get_last_error_message reported.</summary>
    public sealed class OpalException : Exception
    {
        public OpalException(string function, opal_result result, opal_message_id messageId, string nativeMessage)
            : base(Format(function, result, nativeMessage))
        {
            Function = function;
            Result = result;
            MessageId = messageId;
            NativeMessage = nativeMessage;
        }

        /// <summary>The C function that failed, e.g. "opal_context_create".</summary>
        public string Function { get; private set; }

        public opal_result Result { get; private set; }

        public opal_message_id MessageId { get; private set; }

        /// <summary>Opal's message naming the argument and the reason (UTF-8 decoded).</summary>
        public string NativeMessage { get; private set; }

        /// <summary>Throws an OpalException built from this thread's last Opal error if result is
        /// an error (negative; unknown negative codes are errors too).</summary>
        public static void Check(opal_result result, string function)
        {
            if ((int)result >= 0)
                return;
            throw new OpalException(function, result, (opal_message_id)OpalNative.opal_get_last_message_id(),
                                    Utf8.FromNative(OpalNative.opal_get_last_error_message()));
        }

        private static string Format(string function, opal_result result, string nativeMessage)
        {
            var text = new StringBuilder();
            text.Append(function).Append(" failed: ").Append(OpalRuntime.ResultString(result));
            text.Append(" (").Append((int)result).Append(')');
            if (!string.IsNullOrEmpty(nativeMessage))
                text.Append(": ").Append(nativeMessage);
            return text.ToString();
        }
    }

    /// <summary>Opal's packed version numbers: major &lt;&lt; 22 | minor &lt;&lt; 12 | patch.</summary>
    public static class OpalVersion
    {
        /// <summary>The version of the headers this binding was generated from.</summary>
        public const uint Header = OpalNative.OPAL_HEADER_VERSION;

        public static uint Make(uint major, uint minor, uint patch)
        {
            if (minor > 0x3FF || patch > 0xFFF || major > 0x3FF)
                throw new ArgumentOutOfRangeException("major/minor/patch", "major and minor take 10 bits, patch 12");
            return (major << 22) | (minor << 12) | patch;
        }

        public static uint Major(uint version) { return version >> 22; }

        public static uint Minor(uint version) { return (version >> 12) & 0x3FFu; }

        public static uint Patch(uint version) { return version & 0xFFFu; }

        /// <summary>"major.minor.patch".</summary>
        public static string ToString(uint version)
        {
            return Major(version) + "." + Minor(version) + "." + Patch(version);
        }

        /// <summary>The loaded library's version (opal_get_version).</summary>
        public static uint Runtime
        {
            get { return OpalNative.opal_get_version(); }
        }
    }

    /// <summary>The functions of the C ABI that need no context.</summary>
    public static class OpalRuntime
    {
        /// <summary>opal_result_string: "OPAL_ERROR_INVALID_ARGUMENT", or "OPAL_ERROR_UNKNOWN".</summary>
        public static string ResultString(opal_result result)
        {
            return Utf8.FromNative(OpalNative.opal_result_string(result));
        }

        /// <summary>The message of the last failing Opal call on this thread ("" if none).</summary>
        public static string LastErrorMessage
        {
            get { return Utf8.FromNative(OpalNative.opal_get_last_error_message()); }
        }

        /// <summary>The message id of the last failing Opal call on this thread.</summary>
        public static opal_message_id LastMessageId
        {
            get { return (opal_message_id)OpalNative.opal_get_last_message_id(); }
        }
    }

    /// <summary>UTF-8 conversions for the C ABI's strings.</summary>
    public static class Utf8
    {
        /// <summary>Decodes a NUL-terminated UTF-8 string; IntPtr.Zero gives null.</summary>
        public static unsafe string FromNative(IntPtr text)
        {
            if (text == IntPtr.Zero)
                return null;
            byte* bytes = (byte*)text;
            int length = 0;
            while (bytes[length] != 0)
                ++length;
            return FromBytes(bytes, length);
        }

        /// <summary>Decodes a UTF-8 string in a fixed buffer of `capacity` bytes, up to the first NUL.</summary>
        public static unsafe string FromFixedBuffer(byte* bytes, int capacity)
        {
            int length = 0;
            while (length < capacity && bytes[length] != 0)
                ++length;
            return FromBytes(bytes, length);
        }

        private static unsafe string FromBytes(byte* bytes, int length)
        {
            if (length == 0)
                return string.Empty;
            var managed = new byte[length];
            Marshal.Copy((IntPtr)bytes, managed, 0, length);
            return Encoding.UTF8.GetString(managed);
        }
    }

    /// <summary>Receives Opal's log messages; called on the thread that made the Opal call. It must
    /// not call back into the same context. Exceptions it throws are caught (they must not unwind
    /// through native frames) and kept in OpalContext.LastLogHandlerException.</summary>
    public delegate void OpalLogHandler(opal_log_severity severity, opal_message_id messageId, string message);

    /// <summary>Looks up a GL entry point by name in the host's GL context (IntPtr.Zero if missing).</summary>
    public delegate IntPtr OpalGLProcAddressResolver(string name);

    /// <summary>Options for OpalContext; the defaults are those of opal_context_desc_defaults.</summary>
    public sealed class OpalContextOptions
    {
        public OpalContextOptions()
        {
            HeaderVersion = OpalVersion.Header;
            MinSeverity = opal_log_severity.OPAL_LOG_SEVERITY_DEBUG;
        }

        /// <summary>Receives messages at or above MinSeverity; null: none are delivered.</summary>
        public OpalLogHandler LogHandler { get; set; }

        public opal_log_severity MinSeverity { get; set; }

        /// <summary>The version handshake value; leave it at OpalVersion.Header (tests override it).</summary>
        public uint HeaderVersion { get; set; }
    }

    /// <summary>Per-context state the native log callback reaches through log_user_data.</summary>
    internal sealed class LogState
    {
        public LogState(OpalLogHandler handler)
        {
            Handler = handler;
        }

        public readonly OpalLogHandler Handler;
        public Exception LastException;
    }

    /// <summary>Owns a native opal_context. ReleaseHandle destroys it (and then frees the log state).</summary>
    public sealed class OpalContextHandle : SafeHandle
    {
        private GCHandle _logState;

        public OpalContextHandle()
            : base(IntPtr.Zero, true)
        {
        }

        public override bool IsInvalid
        {
            get { return handle == IntPtr.Zero; }
        }

        internal LogState LogState
        {
            get { return _logState.IsAllocated ? (LogState)_logState.Target : null; }
        }

        internal static OpalContextHandle Create(ref opal_context_desc desc, GCHandle logState)
        {
            var result = new OpalContextHandle();
            opal_result status = opal_result.OPAL_OK;
            RuntimeHelpers.PrepareConstrainedRegions();
            try
            {
            }
            finally
            {
                // In a finally block so that no asynchronous exception separates the native
                // creation from the handle taking ownership.
                IntPtr raw;
                status = OpalNative.opal_context_create(ref desc, out raw);
                if ((int)status >= 0)
                {
                    result.SetHandle(raw);
                    result._logState = logState;
                }
            }
            if ((int)status < 0)
            {
                result.SetHandleAsInvalid();
                OpalException.Check(status, "opal_context_create");
            }
            return result;
        }

        /// <summary>opal_context_destroy now; on success the handle becomes invalid.</summary>
        internal opal_result DestroyNow()
        {
            var status = OpalNative.opal_context_destroy(handle);
            if ((int)status >= 0)
            {
                FreeLogState();
                SetHandleAsInvalid();
            }
            return status;
        }

        protected override bool ReleaseHandle()
        {
            // If Opal refuses (it cannot here: backend handles keep this one referenced), the
            // native context lives on and may still log, so its log state must stay allocated.
            if ((int)OpalNative.opal_context_destroy(handle) < 0)
                return false;
            FreeLogState();
            return true;
        }

        private void FreeLogState()
        {
            if (_logState.IsAllocated)
                _logState.Free();
        }
    }

    /// <summary>Owns a native opal_backend and a reference on its context's handle.</summary>
    public sealed class OpalBackendHandle : SafeHandle
    {
        private OpalContextHandle _context;
        private GCHandle _callbackState;

        public OpalBackendHandle()
            : base(IntPtr.Zero, true)
        {
        }

        public override bool IsInvalid
        {
            get { return handle == IntPtr.Zero; }
        }

        internal delegate opal_result CreateFunction(IntPtr context, out IntPtr backend);

        internal static OpalBackendHandle Create(OpalContextHandle context, string function, CreateFunction create,
                                                 GCHandle callbackState)
        {
            var result = new OpalBackendHandle();
            bool contextReferenced = false;
            opal_result status = opal_result.OPAL_OK;
            RuntimeHelpers.PrepareConstrainedRegions();
            try
            {
                context.DangerousAddRef(ref contextReferenced);
            }
            finally
            {
                if (contextReferenced)
                {
                    IntPtr raw;
                    status = create(context.DangerousGetHandle(), out raw);
                    if ((int)status >= 0)
                    {
                        result.SetHandle(raw);
                        result._context = context; // keeps the reference until ReleaseHandle
                        result._callbackState = callbackState;
                    }
                    else
                    {
                        context.DangerousRelease();
                    }
                }
            }
            if ((int)status < 0)
            {
                result.SetHandleAsInvalid();
                OpalException.Check(status, function);
            }
            return result;
        }

        /// <summary>opal_backend_destroy now; on success the handle becomes invalid.</summary>
        internal opal_result DestroyNow()
        {
            var status = OpalNative.opal_backend_destroy(handle);
            if ((int)status >= 0)
            {
                ReleaseOwned();
                SetHandleAsInvalid();
            }
            return status;
        }

        protected override bool ReleaseHandle()
        {
            if ((int)OpalNative.opal_backend_destroy(handle) < 0)
                return false; // the native backend lives on: keep its callback state and context
            ReleaseOwned();
            return true;
        }

        private void ReleaseOwned()
        {
            if (_callbackState.IsAllocated)
                _callbackState.Free();
            var context = _context;
            _context = null;
            if (context != null)
                context.DangerousRelease();
        }
    }

    /// <summary>An Opal context: the root object; create backends from it.</summary>
    public sealed class OpalContext : IDisposable
    {
        private static readonly opal_log_callback LogCallback = OnLog;
        private static readonly IntPtr LogCallbackPointer = Marshal.GetFunctionPointerForDelegate(LogCallback);

        private readonly OpalContextHandle _handle;
        private bool _disposed;

        public OpalContext()
            : this(new OpalContextOptions())
        {
        }

        public OpalContext(OpalLogHandler logHandler, opal_log_severity minSeverity = opal_log_severity.OPAL_LOG_SEVERITY_DEBUG)
            : this(new OpalContextOptions { LogHandler = logHandler, MinSeverity = minSeverity })
        {
        }

        public OpalContext(OpalContextOptions options)
        {
            if (options == null)
                throw new ArgumentNullException("options");
            var desc = default(opal_context_desc);
            OpalException.Check(OpalNative.opal_context_desc_defaults_sized(ref desc, (uint)Marshal.SizeOf(typeof(opal_context_desc))), "opal_context_desc_defaults");
            desc.header_version = options.HeaderVersion;
            desc.log_min_severity = (uint)options.MinSeverity;
            var logState = default(GCHandle);
            if (options.LogHandler != null)
            {
                logState = GCHandle.Alloc(new LogState(options.LogHandler));
                desc.log_callback = LogCallbackPointer;
                desc.log_user_data = GCHandle.ToIntPtr(logState);
            }
            try
            {
                _handle = OpalContextHandle.Create(ref desc, logState);
            }
            catch
            {
                if (logState.IsAllocated)
                    logState.Free();
                throw;
            }
        }

        public OpalContextHandle Handle
        {
            get { return _handle; }
        }

        /// <summary>The last exception a log handler threw (they are caught at the native boundary).</summary>
        public Exception LastLogHandlerException
        {
            get
            {
                var state = _handle.LogState;
                return state == null ? null : state.LastException;
            }
        }

        /// <summary>Creates a null backend (validates every call, renders nothing).</summary>
        public OpalBackend CreateNullBackend()
        {
            ThrowIfDisposed();
            var desc = default(opal_null_backend_desc);
            OpalException.Check(OpalNative.opal_null_backend_desc_defaults_sized(ref desc, (uint)Marshal.SizeOf(typeof(opal_null_backend_desc))), "opal_null_backend_desc_defaults");
            return new OpalBackend(OpalBackendHandle.Create(_handle, "opal_backend_create_null",
                (IntPtr context, out IntPtr backend) => OpalNative.opal_backend_create_null(context, ref desc, out backend),
                default(GCHandle)));
        }

        /// <summary>Creates a GL backend on the GL context current on this thread. The resolver is
        /// kept alive as long as the backend.</summary>
        public OpalBackend CreateGLBackend(OpalGLProcAddressResolver resolver, bool skipStateRestore = false)
        {
            ThrowIfDisposed();
            if (resolver == null)
                throw new ArgumentNullException("resolver");
            var desc = default(opal_gl_backend_desc);
            OpalException.Check(OpalNative.opal_gl_backend_desc_defaults_sized(ref desc, (uint)Marshal.SizeOf(typeof(opal_gl_backend_desc))), "opal_gl_backend_desc_defaults");
            var state = GCHandle.Alloc(resolver);
            desc.get_proc_address = GLProcAddress.Pointer;
            desc.user_data = GCHandle.ToIntPtr(state);
            desc.skip_state_restore = skipStateRestore ? 1u : 0u;
            try
            {
                return new OpalBackend(OpalBackendHandle.Create(_handle, "opal_backend_create_gl",
                    (IntPtr context, out IntPtr backend) => OpalNative.opal_backend_create_gl(context, ref desc, out backend),
                    state));
            }
            catch
            {
                state.Free();
                throw;
            }
        }

        /// <summary>Creates a Vulkan backend; desc holds the host's handles (see opal_vulkan.h).
        /// desc.header is filled in here.</summary>
        public OpalBackend CreateVulkanBackend(opal_vulkan_backend_desc desc)
        {
            ThrowIfDisposed();
            desc.header.type = (uint)opal_vulkan_backend_desc.StructureType;
            desc.header.size = (uint)Marshal.SizeOf(typeof(opal_vulkan_backend_desc));
            return new OpalBackend(OpalBackendHandle.Create(_handle, "opal_backend_create_vulkan",
                (IntPtr context, out IntPtr backend) => OpalNative.opal_backend_create_vulkan(context, ref desc, out backend),
                default(GCHandle)));
        }

        /// <summary>Destroys the context now, as opal_context_destroy does: throws OpalException
        /// (OPAL_ERROR_INVALID_STATE) while backends are alive, and then leaves it usable.</summary>
        public void Destroy()
        {
            ThrowIfDisposed();
            OpalException.Check(_handle.DestroyNow(), "opal_context_destroy");
            _disposed = true;
        }

        /// <summary>Releases the context. With backends still alive the native destruction is
        /// deferred until the last of them is released; the context itself is unusable at once.</summary>
        public void Dispose()
        {
            _disposed = true;
            _handle.Dispose();
        }

        private void ThrowIfDisposed()
        {
            // Tracked here as well: SafeHandle implementations differ on whether a handle that
            // is disposed while referenced (by backends) still accepts DangerousAddRef.
            if (_disposed || _handle.IsClosed)
                throw new ObjectDisposedException("OpalContext");
        }

        [MonoPInvokeCallback(typeof(opal_log_callback))]
        private static void OnLog(uint severity, uint messageId, IntPtr message, IntPtr userData)
        {
            LogState state = null;
            try
            {
                state = (LogState)GCHandle.FromIntPtr(userData).Target;
                state.Handler((opal_log_severity)severity, (opal_message_id)messageId, Utf8.FromNative(message));
            }
            catch (Exception e)
            {
                if (state != null)
                    state.LastException = e;
            }
        }
    }

    /// <summary>The static GL proc-address trampoline (see MonoPInvokeCallbackAttribute).</summary>
    internal static class GLProcAddress
    {
        private static readonly opal_gl_get_proc_address Callback = Resolve;
        public static readonly IntPtr Pointer = Marshal.GetFunctionPointerForDelegate(Callback);

        [MonoPInvokeCallback(typeof(opal_gl_get_proc_address))]
        private static IntPtr Resolve(IntPtr name, IntPtr userData)
        {
            try
            {
                var resolver = (OpalGLProcAddressResolver)GCHandle.FromIntPtr(userData).Target;
                return resolver(Utf8.FromNative(name));
            }
            catch (Exception)
            {
                return IntPtr.Zero; // Opal reports the missing entry point by name
            }
        }
    }

    /// <summary>What opal_backend_get_info reports.</summary>
    public sealed class OpalBackendInfo
    {
        internal OpalBackendInfo(opal_backend_type type, uint apiVersion, string deviceName)
        {
            Type = type;
            ApiVersion = apiVersion;
            DeviceName = deviceName;
        }

        public opal_backend_type Type { get; private set; }

        /// <summary>GL: major*100+minor*10; Vulkan: VK_MAKE_API_VERSION; null: 0.</summary>
        public uint ApiVersion { get; private set; }

        public string DeviceName { get; private set; }
    }

    /// <summary>A backend on the host's device (or the null backend).</summary>
    public sealed class OpalBackend : IDisposable
    {
        private readonly OpalBackendHandle _handle;
        private bool _disposed;

        internal OpalBackend(OpalBackendHandle handle)
        {
            _handle = handle;
        }

        public OpalBackendHandle Handle
        {
            get { return _handle; }
        }

        public unsafe OpalBackendInfo GetInfo()
        {
            ThrowIfDisposed();
            var info = opal_backend_info.Create();
            bool referenced = false;
            try
            {
                _handle.DangerousAddRef(ref referenced);
                OpalException.Check(OpalNative.opal_backend_get_info(_handle.DangerousGetHandle(), ref info),
                                    "opal_backend_get_info");
            }
            finally
            {
                if (referenced)
                    _handle.DangerousRelease();
            }
            return new OpalBackendInfo((opal_backend_type)info.backend_type, info.api_version,
                                       Utf8.FromFixedBuffer(info.device_name, 256));
        }

        public opal_memory_usage GetMemoryUsage()
        {
            ThrowIfDisposed();
            var usage = opal_memory_usage.Create();
            bool referenced = false;
            try
            {
                _handle.DangerousAddRef(ref referenced);
                OpalException.Check(OpalNative.opal_backend_get_memory_usage(_handle.DangerousGetHandle(), ref usage),
                                    "opal_backend_get_memory_usage");
            }
            finally
            {
                if (referenced)
                    _handle.DangerousRelease();
            }
            return usage;
        }

        /// <summary>opal_test_scene_render. For GL and Vulkan, chain the backend's targets struct
        /// into frame.header.next (pinned by the caller for the duration of the call).</summary>
        public void RenderTestScene(ref opal_frame_desc frame, ref opal_test_scene_desc scene)
        {
            ThrowIfDisposed();
            bool referenced = false;
            try
            {
                _handle.DangerousAddRef(ref referenced);
                OpalException.Check(OpalNative.opal_test_scene_render(_handle.DangerousGetHandle(), ref frame, ref scene),
                                    "opal_test_scene_render");
            }
            finally
            {
                if (referenced)
                    _handle.DangerousRelease();
            }
        }

        /// <summary>Destroys the backend now, as opal_backend_destroy does; throws OpalException on failure.</summary>
        public void Destroy()
        {
            ThrowIfDisposed();
            OpalException.Check(_handle.DestroyNow(), "opal_backend_destroy");
            _disposed = true;
        }

        public void Dispose()
        {
            _disposed = true;
            _handle.Dispose();
        }

        private void ThrowIfDisposed()
        {
            if (_disposed || _handle.IsClosed)
                throw new ObjectDisposedException("OpalBackend");
        }
    }
}
