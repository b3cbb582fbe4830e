// BindingTests.cs — the C# binding against the built libopal: the generated P/Invoke layer
// (Opal.Native) with exact result codes and message ids, and the wrapper (Opal) on top.
// Run: mono OpalBindingTests.exe [name-filter]

using System;
using System.Collections.Generic;
using System.Reflection;
using System.Runtime.InteropServices;
using Opal.Native;

namespace Opal.Tests
{
    /// <summary>Marks native-callable static methods for AOT runtimes (recognised by name).</summary>
    [AttributeUsage(AttributeTargets.Method)]
    internal sealed class MonoPInvokeCallbackAttribute : Attribute
    {
        public MonoPInvokeCallbackAttribute(Type delegateType)
        {
            DelegateType = delegateType;
        }

        public Type DelegateType { get; private set; }
    }

    public static unsafe class BindingTests
    {
        private const int InvalidArgument = -1;
        private const int VersionMismatch = -4;
        private const int InvalidState = -10;

        // ---- spherical-harmonics toolkit (opal_prt.h) ---------------------------------------

        private static void ShCoefficientCount()
        {
            for (uint order = 2; order <= 6; ++order)
            {
                uint count = 0;
                Check.Equal(opal_result.OPAL_OK, OpalNative.opal_sh_coefficient_count(order, ref count), "count");
                Check.Equal(order * order, count, "order " + order);
            }
        }

        // A sphere light r = 1 at d = 3 is the cap with sin(tau) = 1/3.
        private static void ShSphereLightValues()
        {
            float[] center = { 0.0f, 0.0f, 3.0f };
            float[] radiance = { 1.0f, 2.0f, 0.5f };
            float[] coefficients = new float[3 * 9];
            Check.Equal(opal_result.OPAL_OK,
                        OpalNative.opal_sh_project_sphere(3, ref center[0], 1.0f, ref radiance[0], ref coefficients[0],
                                                          (uint)coefficients.Length),
                        "opal_sh_project_sphere");
            for (int channel = 0; channel < 3; ++channel)
            {
                Check.True(Math.Abs(coefficients[channel * 9 + 0] - 0.101368 * radiance[channel]) < 1e-5,
                           "l_00 of channel " + channel);
                Check.True(Math.Abs(coefficients[channel * 9 + 2] - 0.170554 * radiance[channel]) < 1e-5,
                           "l_10 of channel " + channel);
                Check.True(Math.Abs(coefficients[channel * 9 + 1]) < 1e-6, "l_1-1 of channel " + channel);
            }
        }

        private static void ShBadInputNamesTheArgument()
        {
            uint count = 0;
            Check.Equal(opal_result.OPAL_ERROR_INVALID_ARGUMENT, OpalNative.opal_sh_coefficient_count(7, ref count),
                        "order 7");
            Check.Contains("order", Marshal.PtrToStringAnsi(OpalNative.opal_get_last_error_message()), "message");
            float[] direction = { 0.0f, 0.0f, 0.0f };
            float[] values = new float[9];
            Check.Equal(opal_result.OPAL_ERROR_INVALID_ARGUMENT,
                        OpalNative.opal_sh_evaluate(3, ref direction[0], ref values[0], (uint)values.Length),
                        "zero direction");
            Check.Contains("direction", Marshal.PtrToStringAnsi(OpalNative.opal_get_last_error_message()), "message");
        }

        // ---- helpers ---------------------------------------------------------------------------

        private static opal_context_desc ContextDesc()
        {
            var desc = default(opal_context_desc);
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_context_desc_defaults(ref desc), "opal_context_desc_defaults");
            return desc;
        }

        private static IntPtr CreateContext()
        {
            var desc = ContextDesc();
            IntPtr context;
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_context_create(ref desc, out context), "opal_context_create");
            Check.NotEqual(IntPtr.Zero, context, "context handle");
            return context;
        }

        private static IntPtr CreateNullBackend(IntPtr context)
        {
            var desc = default(opal_null_backend_desc);
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_null_backend_desc_defaults(ref desc), "null backend defaults");
            IntPtr backend;
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_backend_create_null(context, ref desc, out backend),
                        "opal_backend_create_null");
            Check.NotEqual(IntPtr.Zero, backend, "backend handle");
            return backend;
        }

        private static void Destroy(IntPtr context, IntPtr backend)
        {
            if (backend != IntPtr.Zero)
                Check.Equal(opal_result.OPAL_OK, OpalNative.opal_backend_destroy(backend), "opal_backend_destroy");
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_context_destroy(context), "opal_context_destroy");
        }

        /// <summary>Checks the result and this thread's last message id of a failed call.</summary>
        private static void ExpectError(int expected, opal_message_id expectedId, opal_result actual, string what)
        {
            Check.Equal(expected, (int)actual, what + ": result");
            Check.Equal(expectedId, OpalRuntime.LastMessageId, what + ": message id");
            Check.True(OpalRuntime.LastErrorMessage.Length > 0, what + ": the last error message is empty");
        }

        private static opal_result CreateContextRaw(opal_context_desc* desc, IntPtr* handle)
        {
            *handle = new IntPtr(0x5A5A5A5A); // a failing call must reset the output to NULL
            return OpalNative.opal_context_create(desc, handle);
        }

        // ---- generated layer -------------------------------------------------------------------

        private static void EveryEntryPointResolves()
        {
            int count = 0;
            foreach (var method in typeof(OpalNative).GetMethods(BindingFlags.Public | BindingFlags.Static))
            {
                if (method.GetCustomAttributes(typeof(DllImportAttribute), false).Length == 0)
                    continue;
                try
                {
                    Marshal.Prelink(method);
                }
                catch (EntryPointNotFoundException)
                {
                    throw new CheckFailedException(method.Name + " is declared in the headers but libopal does not export it");
                }
                ++count;
            }
            Check.True(count >= 17, "at least the 17 core entry points are declared, found " + count);
        }

        private static void StructCreateHelpersSetTheHeader()
        {
            var frame = opal_frame_desc.Create();
            Check.Equal((uint)opal_structure_type.OPAL_STRUCTURE_TYPE_FRAME_DESC, frame.header.type, "frame header.type");
            Check.Equal((uint)Marshal.SizeOf(typeof(opal_frame_desc)), frame.header.size, "frame header.size");
            Check.Equal(IntPtr.Zero, frame.header.next, "frame header.next");
            var info = opal_backend_info.Create();
            Check.Equal(5u, info.header.type, "backend info header.type");
            Check.Equal(280u, info.header.size, "sizeof(opal_backend_info): 16 + 4 + 4 + 256");
        }

        private static void DescDefaultsMatchTheHeaders()
        {
            var desc = ContextDesc();
            Check.Equal((uint)opal_structure_type.OPAL_STRUCTURE_TYPE_CONTEXT_DESC, desc.header.type, "context header.type");
            Check.Equal((uint)Marshal.SizeOf(typeof(opal_context_desc)), desc.header.size, "context header.size");
            Check.Equal(OpalNative.OPAL_HEADER_VERSION, desc.header_version, "header_version");
            Check.Equal(0u, desc.log_min_severity, "log_min_severity");
            Check.Equal(IntPtr.Zero, desc.log_callback, "log_callback");
            Check.Equal(IntPtr.Zero, desc.allocate, "allocate");
            Check.Equal(IntPtr.Zero, desc.free, "free");

            var frame = default(opal_frame_desc);
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_frame_desc_defaults(ref frame), "opal_frame_desc_defaults");
            Check.Equal((uint)opal_structure_type.OPAL_STRUCTURE_TYPE_FRAME_DESC, frame.header.type, "frame header.type");
            Check.Equal((uint)Marshal.SizeOf(typeof(opal_frame_desc)), frame.header.size, "frame header.size");
            for (int i = 0; i < 16; ++i)
            {
                float identity = i % 5 == 0 ? 1.0f : 0.0f;
                Check.Equal(identity, frame.view[i], "view[" + i + "]");
                Check.Equal(identity, frame.projection[i], "projection[" + i + "]");
            }
            Check.Equal((uint)opal_clip_depth.OPAL_CLIP_DEPTH_BACKEND_DEFAULT, frame.clip_depth, "clip_depth");
            Check.Equal(0u, frame.viewport_width, "viewport_width");
            Check.Equal(0u, frame.viewport_height, "viewport_height");

            var scene = default(opal_test_scene_desc);
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_test_scene_desc_defaults(ref scene), "opal_test_scene_desc_defaults");
            Check.Equal((uint)opal_structure_type.OPAL_STRUCTURE_TYPE_TEST_SCENE_DESC, scene.header.type, "scene header.type");
            Check.Equal((uint)Marshal.SizeOf(typeof(opal_test_scene_desc)), scene.header.size, "scene header.size");
            Check.Equal((uint)opal_test_scene.OPAL_TEST_SCENE_LIT_MESH, scene.scene, "scene");

            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_NULL_ARGUMENT,
                        OpalNative.opal_frame_desc_defaults((opal_frame_desc*)null), "opal_frame_desc_defaults(NULL)");
        }

        // ---- context ----------------------------------------------------------------------------

        private static void ContextCreateDestroy()
        {
            var context = CreateContext();
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_context_destroy(context), "opal_context_destroy");
            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_NULL_ARGUMENT,
                        OpalNative.opal_context_destroy(IntPtr.Zero), "opal_context_destroy(NULL)");
        }

        private static void VersionHandshake()
        {
            Check.Equal(8192u, OpalNative.OPAL_HEADER_VERSION, "OPAL_HEADER_VERSION for 0.2.0");
            Check.Equal(OpalNative.OPAL_HEADER_VERSION, OpalNative.opal_get_version(), "opal_get_version()");
            Check.Equal(OpalVersion.Make((uint)OpalNative.OPAL_VERSION_MAJOR, (uint)OpalNative.OPAL_VERSION_MINOR,
                                         (uint)OpalNative.OPAL_VERSION_PATCH), OpalVersion.Header, "OpalVersion.Make");
            Check.Equal(0u, OpalVersion.Major(OpalVersion.Runtime), "runtime major");
            Check.Equal(2u, OpalVersion.Minor(OpalVersion.Runtime), "runtime minor");
            Check.Equal("1.2.3", OpalVersion.ToString(OpalVersion.Make(1, 2, 3)), "OpalVersion.ToString");

            var desc = ContextDesc();
            IntPtr context;
            desc.header_version = OpalNative.OPAL_HEADER_VERSION;
            Check.Equal(opal_result.OPAL_OK, CreateContextRaw(&desc, &context), "OPAL_HEADER_VERSION is accepted");
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_context_destroy(context), "destroy");

            desc.header_version = OpalVersion.Make((uint)OpalNative.OPAL_VERSION_MAJOR + 1, 0, 0);
            ExpectError(VersionMismatch, opal_message_id.OPAL_MESSAGE_VERSION_MISMATCH, CreateContextRaw(&desc, &context),
                        "a different major version");
            Check.Equal(IntPtr.Zero, context, "output after VERSION_MISMATCH");

            desc.header_version = 0;
            Check.Equal(InvalidArgument, (int)CreateContextRaw(&desc, &context), "header_version 0");
            Check.Equal(IntPtr.Zero, context, "output after header_version 0");
            Check.Contains("header_version", OpalRuntime.LastErrorMessage, "message for header_version 0");
        }

        private static void ResultStrings()
        {
            foreach (opal_result value in Enum.GetValues(typeof(opal_result)))
            {
                if (value == opal_result.OPAL_RESULT_MAX_ENUM)
                    continue;
                Check.Equal(value.ToString(), OpalRuntime.ResultString(value), "opal_result_string(" + (int)value + ")");
            }
            Check.Equal("OPAL_ERROR_INVALID_ARGUMENT", OpalRuntime.ResultString((opal_result)(-1)), "-1");
            Check.Equal("OPAL_ERROR_INVALID_STATE", OpalRuntime.ResultString((opal_result)(-10)), "-10");
            Check.Equal("OPAL_ERROR_UNKNOWN", OpalRuntime.ResultString((opal_result)(-1000)), "unknown negative code");
            Check.Equal("OPAL_ERROR_UNKNOWN", OpalRuntime.ResultString((opal_result)12345), "unknown positive code");
        }

        private static void ArgumentErrors()
        {
            IntPtr context;
            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_NULL_ARGUMENT, CreateContextRaw(null, &context),
                        "NULL desc");
            Check.Equal(IntPtr.Zero, context, "output after NULL desc");
            Check.Contains("desc", OpalRuntime.LastErrorMessage, "the message names the argument");

            var desc = ContextDesc();
            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_NULL_ARGUMENT,
                        OpalNative.opal_context_create(&desc, null), "NULL out");
            Check.Contains("out", OpalRuntime.LastErrorMessage, "the message names the output argument");

            desc = ContextDesc();
            desc.header.type = (uint)opal_structure_type.OPAL_STRUCTURE_TYPE_FRAME_DESC;
            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_WRONG_STRUCT_TYPE, CreateContextRaw(&desc, &context),
                        "wrong header.type");
            Check.Equal(IntPtr.Zero, context, "output after wrong header.type");

            desc = ContextDesc();
            desc.header.size = 8;
            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_WRONG_STRUCT_SIZE, CreateContextRaw(&desc, &context),
                        "header.size smaller than the first release's struct");
            desc.header.size = 0;
            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_WRONG_STRUCT_SIZE, CreateContextRaw(&desc, &context),
                        "header.size 0");

            desc = ContextDesc();
            desc.log_min_severity = 4;
            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_ENUM_OUT_OF_RANGE, CreateContextRaw(&desc, &context),
                        "log_min_severity out of range");

            desc = ContextDesc();
            desc.allocate = new IntPtr(0x1000); // never called: the desc is rejected first
            Check.Equal(InvalidArgument, (int)CreateContextRaw(&desc, &context), "allocate without free");
            Check.Equal(IntPtr.Zero, context, "output after allocate without free");

            desc = ContextDesc();
            var chained = opal_null_backend_desc.Create();
            desc.header.next = (IntPtr)(&chained);
            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT,
                        CreateContextRaw(&desc, &context), "a chained struct the function does not accept");
        }

        private static void LargerStructSizes()
        {
            // A caller compiled against newer headers passes a bigger struct: accepted when the
            // bytes Opal does not know are zero, rejected otherwise.
            int size = Marshal.SizeOf(typeof(opal_context_desc));
            int bigger = size + 16;
            IntPtr memory = Marshal.AllocHGlobal(bigger);
            try
            {
                byte* bytes = (byte*)memory;
                for (int i = 0; i < bigger; ++i)
                    bytes[i] = 0;
                var desc = (opal_context_desc*)memory;
                *desc = ContextDesc();
                desc->header.size = (uint)bigger;
                IntPtr context;
                Check.Equal(opal_result.OPAL_OK, CreateContextRaw(desc, &context), "larger size, zero tail");
                Check.Equal(opal_result.OPAL_OK, OpalNative.opal_context_destroy(context), "destroy");
                bytes[size + 3] = 1;
                Check.Equal(InvalidArgument, (int)CreateContextRaw(desc, &context), "larger size, non-zero tail");
                Check.Equal(IntPtr.Zero, context, "output after a non-zero tail");
            }
            finally
            {
                Marshal.FreeHGlobal(memory);
            }
        }

        // ---- logging ----------------------------------------------------------------------------

        private sealed class Received
        {
            public uint Severity;
            public uint MessageId;
            public string Text;
            public IntPtr UserData;
        }

        private static readonly List<Received> RawMessages = new List<Received>();
        private static readonly opal_log_callback RawLog = OnRawLog;

        [MonoPInvokeCallback(typeof(opal_log_callback))]
        private static void OnRawLog(uint severity, uint messageId, IntPtr message, IntPtr userData)
        {
            RawMessages.Add(new Received { Severity = severity, MessageId = messageId, Text = Utf8.FromNative(message),
                                           UserData = userData });
        }

        private static void LogCallbackReceivesSeverityIdAndText()
        {
            RawMessages.Clear();
            var desc = ContextDesc();
            desc.log_callback = Marshal.GetFunctionPointerForDelegate(RawLog);
            desc.log_user_data = new IntPtr(0xC0FFEE);
            IntPtr context;
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_context_create(ref desc, out context), "create with a log callback");
            var backend = CreateNullBackend(context);
            Check.True(RawMessages.Exists(m => m.MessageId == (uint)opal_message_id.OPAL_MESSAGE_BACKEND_CREATED),
                       "a successful backend creation logs OPAL_MESSAGE_BACKEND_CREATED");

            RawMessages.Clear();
            IntPtr second;
            var result = OpalNative.opal_backend_create_null(context, (opal_null_backend_desc*)null, &second);
            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_NULL_ARGUMENT, result, "NULL null-backend desc");
            Check.True(RawMessages.Count >= 1, "the failure reached the log callback");
            var last = RawMessages[RawMessages.Count - 1];
            Check.Equal((uint)opal_log_severity.OPAL_LOG_SEVERITY_ERROR, last.Severity, "severity of the failure");
            Check.Equal((uint)opal_message_id.OPAL_MESSAGE_NULL_ARGUMENT, last.MessageId, "message id of the failure");
            Check.Equal(OpalRuntime.LastErrorMessage, last.Text, "log text equals opal_get_last_error_message()");
            Check.Equal(new IntPtr(0xC0FFEE), last.UserData, "user data is passed through unchanged");
            Destroy(context, backend);
        }

        private static void LogMinimumSeverityFilters()
        {
            RawMessages.Clear();
            var desc = ContextDesc();
            desc.log_callback = Marshal.GetFunctionPointerForDelegate(RawLog);
            desc.log_min_severity = (uint)opal_log_severity.OPAL_LOG_SEVERITY_ERROR;
            IntPtr context;
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_context_create(ref desc, out context), "create");
            var backend = CreateNullBackend(context);
            IntPtr second;
            OpalNative.opal_backend_create_null(context, (opal_null_backend_desc*)null, &second);
            Check.True(RawMessages.Count >= 1, "the error is delivered");
            foreach (var m in RawMessages)
                Check.Equal((uint)opal_log_severity.OPAL_LOG_SEVERITY_ERROR, m.Severity, "only ERROR passes the filter");
            Destroy(context, backend);
        }

        private static void WrapperLogHandlerSurvivesGarbageCollection()
        {
            var received = new List<KeyValuePair<opal_message_id, string>>();
            var severities = new List<opal_log_severity>();
            using (var context = new OpalContext((severity, id, text) =>
            {
                severities.Add(severity);
                received.Add(new KeyValuePair<opal_message_id, string>(id, text));
            }))
            {
                for (int i = 0; i < 3; ++i)
                {
                    GC.Collect();
                    GC.WaitForPendingFinalizers();
                }
                using (var backend = context.CreateNullBackend())
                {
                    received.Clear();
                    severities.Clear();
                    var frame = opal_frame_desc.Create();
                    var scene = opal_test_scene_desc.Create();
                    scene.scene = 77;
                    var e = Check.Throws<OpalException>(() => backend.RenderTestScene(ref frame, ref scene), "bad scene enum");
                    Check.Equal(opal_result.OPAL_ERROR_INVALID_ARGUMENT, e.Result, "result");
                    Check.Equal(opal_message_id.OPAL_MESSAGE_ENUM_OUT_OF_RANGE, e.MessageId, "message id");
                    Check.True(received.Count >= 1, "the handler was called after GC");
                    Check.Equal(opal_message_id.OPAL_MESSAGE_ENUM_OUT_OF_RANGE, received[received.Count - 1].Key, "logged id");
                    Check.Equal(e.NativeMessage, received[received.Count - 1].Value, "logged text");
                    Check.Equal(opal_log_severity.OPAL_LOG_SEVERITY_ERROR, severities[severities.Count - 1], "logged severity");
                }
            }
        }

        private static void WrapperLogHandlerExceptionsStayManaged()
        {
            using (var context = new OpalContext((severity, id, text) => { throw new InvalidOperationException("handler"); }))
            using (var backend = context.CreateNullBackend())
            {
                Check.True(context.LastLogHandlerException is InvalidOperationException,
                           "the handler's exception is kept, not thrown through native code");
                Check.Equal(opal_backend_type.OPAL_BACKEND_TYPE_NULL, backend.GetInfo().Type, "the context still works");
            }
        }

        // ---- null backend -----------------------------------------------------------------------

        private static void NullBackendLifecycle()
        {
            var context = CreateContext();
            var backend = CreateNullBackend(context);

            var info = opal_backend_info.Create();
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_backend_get_info(backend, ref info), "opal_backend_get_info");
            Check.Equal((uint)opal_backend_type.OPAL_BACKEND_TYPE_NULL, info.backend_type, "backend_type");
            Check.Equal(0u, info.api_version, "api_version of the null backend");
            string name = Utf8.FromFixedBuffer(info.device_name, 256);
            Check.True(name.Length > 0 && name.Length < 256, "device_name is a non-empty NUL-terminated string");

            var badInfo = opal_backend_info.Create();
            badInfo.header.type = (uint)opal_structure_type.OPAL_STRUCTURE_TYPE_MEMORY_USAGE;
            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_WRONG_STRUCT_TYPE,
                        OpalNative.opal_backend_get_info(backend, ref badInfo), "info with the wrong header.type");
            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_NULL_ARGUMENT,
                        OpalNative.opal_backend_get_info(backend, (opal_backend_info*)null), "info NULL");

            var usage = opal_memory_usage.Create();
            usage.buffer_bytes = usage.texture_bytes = usage.buffer_count = usage.texture_count = 0xDEAD;
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_backend_get_memory_usage(backend, ref usage), "memory usage");
            Check.Equal(0ul, usage.buffer_bytes, "buffer_bytes");
            Check.Equal(0ul, usage.texture_bytes, "texture_bytes");
            Check.Equal(0ul, usage.buffer_count, "buffer_count");
            Check.Equal(0ul, usage.texture_count, "texture_count");

            var frame = default(opal_frame_desc);
            var scene = default(opal_test_scene_desc);
            OpalNative.opal_frame_desc_defaults(ref frame);
            OpalNative.opal_test_scene_desc_defaults(ref scene);
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_test_scene_render(backend, ref frame, ref scene),
                        "test scene on the null backend");
            scene.scene = (uint)opal_test_scene.OPAL_TEST_SCENE_HOST_DEPTH_TEST;
            scene.clear = 1;
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_test_scene_render(backend, ref frame, ref scene),
                        "host-depth scene on the null backend");

            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_NULL_ARGUMENT,
                        OpalNative.opal_test_scene_render(backend, null, &scene), "render with a NULL frame");
            var nanScene = scene;
            nanScene.clear_color[1] = float.NaN;
            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_NOT_FINITE,
                        OpalNative.opal_test_scene_render(backend, ref frame, ref nanScene), "NaN clear colour");
            var wrongScene = scene;
            wrongScene.header.type = (uint)opal_structure_type.OPAL_STRUCTURE_TYPE_FRAME_DESC;
            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_WRONG_STRUCT_TYPE,
                        OpalNative.opal_test_scene_render(backend, ref frame, ref wrongScene), "scene with the wrong type");
            var unknown = opal_null_backend_desc.Create();
            var chainedFrame = frame;
            chainedFrame.header.next = (IntPtr)(&unknown);
            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT,
                        OpalNative.opal_test_scene_render(backend, ref chainedFrame, ref scene),
                        "a frame chaining a struct that is no target");

            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_backend_destroy(backend), "opal_backend_destroy");
            ExpectError(InvalidArgument, opal_message_id.OPAL_MESSAGE_NULL_ARGUMENT,
                        OpalNative.opal_backend_destroy(IntPtr.Zero), "opal_backend_destroy(NULL)");
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_context_destroy(context), "opal_context_destroy");
        }

        private static void ContextWithLiveBackendIsInvalidState()
        {
            var context = CreateContext();
            var backend = CreateNullBackend(context);
            ExpectError(InvalidState, opal_message_id.OPAL_MESSAGE_OBJECTS_STILL_ALIVE,
                        OpalNative.opal_context_destroy(context), "destroying a context with a live backend");
            // Nothing was destroyed: the backend still works.
            var info = opal_backend_info.Create();
            Check.Equal(opal_result.OPAL_OK, OpalNative.opal_backend_get_info(backend, ref info), "backend after refusal");
            Destroy(context, backend);
        }

        // ---- wrapper ----------------------------------------------------------------------------

        private static void WrapperContextAndNullBackend()
        {
            var context = new OpalContext();
            Check.True(!context.Handle.IsInvalid, "context handle is valid");
            using (var backend = context.CreateNullBackend())
            {
                var info = backend.GetInfo();
                Check.Equal(opal_backend_type.OPAL_BACKEND_TYPE_NULL, info.Type, "info.Type");
                Check.Equal(0u, info.ApiVersion, "info.ApiVersion");
                Check.True(!string.IsNullOrEmpty(info.DeviceName), "info.DeviceName");
                var usage = backend.GetMemoryUsage();
                Check.Equal(0ul, usage.buffer_bytes + usage.texture_bytes, "no GPU memory on the null backend");
                var frame = opal_frame_desc.Create();
                var scene = opal_test_scene_desc.Create();
                backend.RenderTestScene(ref frame, ref scene);

                var e = Check.Throws<OpalException>(() => context.Destroy(), "Destroy() with a live backend");
                Check.Equal(opal_result.OPAL_ERROR_INVALID_STATE, e.Result, "Destroy() result");
                Check.Equal(opal_message_id.OPAL_MESSAGE_OBJECTS_STILL_ALIVE, e.MessageId, "Destroy() message id");
                Check.Equal("opal_context_destroy", e.Function, "Function");
                Check.Contains("OPAL_ERROR_INVALID_STATE (-10)", e.Message, "exception message");
                Check.True(!context.Handle.IsClosed, "the refused context is still usable");
            }
            context.Destroy();
            Check.True(context.Handle.IsClosed, "Destroy() closes the handle");
            Check.Throws<ObjectDisposedException>(() => context.CreateNullBackend(), "use after Destroy()");
            context.Dispose(); // idempotent
        }

        private static void WrapperDisposeOrderIsSafe()
        {
            // Disposing the context first defers its native destruction to the last backend's release.
            var context = new OpalContext();
            var backend = context.CreateNullBackend();
            context.Dispose();
            Check.Throws<ObjectDisposedException>(() => context.CreateNullBackend(), "context use after Dispose()");
            Check.True(!context.Handle.IsInvalid, "the native context lives while the backend does");
            Check.Equal(opal_backend_type.OPAL_BACKEND_TYPE_NULL, backend.GetInfo().Type, "the backend still works");
            backend.Dispose();
            Check.True(backend.Handle.IsClosed, "the backend handle is closed");
            Check.True(context.Handle.IsClosed, "releasing the last backend released the context");
            Check.Throws<ObjectDisposedException>(() => backend.GetInfo(), "backend use after Dispose()");
            context.Dispose(); // idempotent
            backend.Dispose();
        }

        private static void WrapperErrorsBecomeExceptions()
        {
            var e = Check.Throws<OpalException>(() => new OpalContext(new OpalContextOptions { HeaderVersion = 0 }),
                                                "header_version 0");
            Check.Equal(opal_result.OPAL_ERROR_INVALID_ARGUMENT, e.Result, "result for header_version 0");
            Check.Equal(OpalRuntime.LastErrorMessage, e.NativeMessage, "NativeMessage is opal_get_last_error_message()");
            Check.Equal(OpalRuntime.LastMessageId, e.MessageId, "MessageId is opal_get_last_message_id()");

            e = Check.Throws<OpalException>(() => new OpalContext(new OpalContextOptions
            {
                HeaderVersion = OpalVersion.Make(OpalVersion.Major(OpalVersion.Header) + 1, 0, 0)
            }), "a different major version");
            Check.Equal(opal_result.OPAL_ERROR_VERSION_MISMATCH, e.Result, "result for a different major");
            Check.Equal(opal_message_id.OPAL_MESSAGE_VERSION_MISMATCH, e.MessageId, "message id for a different major");
            Check.Equal("opal_context_create", e.Function, "Function");

            e = Check.Throws<OpalException>(() => new OpalContext(new OpalContextOptions
            {
                MinSeverity = (opal_log_severity)9
            }), "a severity out of range");
            Check.Equal(opal_message_id.OPAL_MESSAGE_ENUM_OUT_OF_RANGE, e.MessageId, "message id for a bad severity");
        }

        private static void WrapperGLBackendWithoutContextFails()
        {
            // No GL context exists here: the resolver finds nothing and creation must fail cleanly.
            var asked = new List<string>();
            using (var context = new OpalContext())
            {
                var e = Check.Throws<OpalException>(() => context.CreateGLBackend(name =>
                {
                    asked.Add(name);
                    return IntPtr.Zero;
                }), "GL backend without GL");
                Check.Equal(opal_result.OPAL_ERROR_UNSUPPORTED, e.Result, "result without a GL context");
                Check.True(asked.Count >= 1 && asked[0].StartsWith("gl", StringComparison.Ordinal),
                           "the resolver was asked for gl* entry points");
                context.Destroy(); // no backend leaked from the failure
            }
        }

        public static int Main(string[] args)
        {
            Harness.Test("every_entry_point_resolves", EveryEntryPointResolves);
            Harness.Test("struct_create_helpers", StructCreateHelpersSetTheHeader);
            Harness.Test("desc_defaults", DescDefaultsMatchTheHeaders);
            Harness.Test("context_create_destroy", ContextCreateDestroy);
            Harness.Test("version_handshake", VersionHandshake);
            Harness.Test("result_strings", ResultStrings);
            Harness.Test("argument_errors", ArgumentErrors);
            Harness.Test("larger_struct_sizes", LargerStructSizes);
            Harness.Test("log_callback", LogCallbackReceivesSeverityIdAndText);
            Harness.Test("log_min_severity", LogMinimumSeverityFilters);
            Harness.Test("null_backend", NullBackendLifecycle);
            Harness.Test("context_with_live_backend", ContextWithLiveBackendIsInvalidState);
            Harness.Test("wrapper_context_and_null_backend", WrapperContextAndNullBackend);
            Harness.Test("wrapper_dispose_order", WrapperDisposeOrderIsSafe);
            Harness.Test("wrapper_exceptions", WrapperErrorsBecomeExceptions);
            Harness.Test("wrapper_log_handler_gc", WrapperLogHandlerSurvivesGarbageCollection);
            Harness.Test("wrapper_log_handler_exceptions", WrapperLogHandlerExceptionsStayManaged);
            Harness.Test("wrapper_gl_backend_without_context", WrapperGLBackendWithoutContextFails);
            Harness.Test("sh_coefficient_count", ShCoefficientCount);
            Harness.Test("sh_sphere_light_values", ShSphereLightValues);
            Harness.Test("sh_bad_input", ShBadInputNamesTheArgument);
            // Each module's tests (tests/<Module>Tests.cs) register themselves through a static
            // Register(); found by reflection, so a new module's file needs no line here.
            int modules = 0;
            foreach (Type type in typeof(BindingTests).Assembly.GetTypes())
            {
                MethodInfo register = type.GetMethod("Register", BindingFlags.Public | BindingFlags.Static,
                                                     null, Type.EmptyTypes, null);
                if (type != typeof(BindingTests) && type.Name.EndsWith("Tests", StringComparison.Ordinal) &&
                    register != null)
                {
                    register.Invoke(null, null);
                    ++modules;
                }
            }
            if (modules == 0)
            {
                Console.WriteLine("FAIL  no module test registered itself");
                return 1;
            }
            return Harness.Run(args.Length > 0 ? args[0] : null);
        }
    }
}
