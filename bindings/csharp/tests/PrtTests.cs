// PrtTests.cs — the PrtLighting wrapper (OpalPrt.cs) against known answers of precomputed
// radiance transfer (Sloan, Kautz & Snyder 2002; the SIGGRAPH 2005 course "Precomputed Radiance
// Transfer: Theory and Practice"; each test states the identity it checks).

using System;
using Opal.Native;

namespace Opal.Tests
{
    public static class PrtTests
    {
        private static readonly double SqrtPi = Math.Sqrt(Math.PI);

        private static void Near(double expected, double actual, double tolerance, string what)
        {
            Check.True(Math.Abs(expected - actual) <= tolerance,
                       string.Format("{0}: expected {1} +- {2}, got {3}", what, expected, tolerance, actual));
        }

        // A flat triangle facing +z: nothing occludes it.
        private static PrtMesh FlatTriangle(float[] albedos = null)
        {
            return new PrtMesh(new float[] { 0, 0, 0, 1, 0, 0, 0, 1, 0 }, new float[] { 0, 0, 1, 0, 0, 1, 0, 0, 1 },
                               new uint[] { 0, 1, 2 }, albedos);
        }

        // A constant map of radiance 1 projects to l_00 = 2 sqrt(pi), the rest 0; rotation is
        // orthogonal: rotating by R then by R^T gives the vector back.
        private static void ShWrapperProjectionAndRotation()
        {
            const int w = 64, h = 32;
            var map = new float[w * h * 3];
            for (int i = 0; i < map.Length; ++i)
                map[i] = 1.0f;
            float[] l = SphericalHarmonics.ProjectEquirect(map, w, h, 4);
            Check.Equal(48, l.Length, "3 * 16 coefficients");
            for (int c = 0; c < 3; ++c)
            {
                Near(2.0 * SqrtPi, l[c * 16], 1e-5, "l_00 of channel " + c);
                // phi is integrated exactly (m != 0 vanish to rounding); theta by the midpoint rule,
                // whose error on the zonal terms (i = 2, 6, 12) is O(h^2), h = pi / 32.
                for (int i = 1; i < 16; ++i)
                    Near(0.0, l[c * 16 + i], i == 2 || i == 6 || i == 12 ? 1e-2 : 1e-5, "l_" + i + " of channel " + c);
            }
            double a = 0.7, ca = Math.Cos(a), sa = Math.Sin(a);
            float[] r = { (float)ca, (float)sa, 0, (float)-sa, (float)ca, 0, 0, 0, 1 };  // about +z, column-major
            float[] rt = { r[0], r[3], r[6], r[1], r[4], r[7], r[2], r[5], r[8] };
            var v = new float[25];
            for (int i = 0; i < 25; ++i)
                v[i] = (float)Math.Sin(1.3 * i + 0.2);
            float[] back = SphericalHarmonics.Rotate(5, rt, 1, SphericalHarmonics.Rotate(5, r, 1, v));
            for (int i = 0; i < 25; ++i)
                Near(v[i], back[i], 1e-5, "coefficient " + i + " after R then R^T");
        }

        // Unshadowed transfer of a point with normal +z is rho (0.282095, _, 0.325735,
        // ...) at l = 0 and l = 1 (m = 0); m != 0 coefficients vanish. Monte Carlo with 4096
        // stratified rays: well within 5e-3.
        private static void PrtBakeUnshadowedClosedForm()
        {
            var settings = new PrtBakeSettings
            {
                Order = 3,
                Mode = opal_prt_bake_mode.OPAL_PRT_BAKE_MODE_UNSHADOWED,
                RaysPerVertex = 4096,
                Seed = 3,
            };
            float[] t = Prt.BakeDiffuse(FlatTriangle(), settings);
            Check.Equal(27, t.Length, "3 vertices x 9 coefficients");
            for (int v = 0; v < 3; ++v)
            {
                Near(0.282095, t[v * 9 + 0], 5e-3, "T_00 of vertex " + v);
                Near(0.325735, t[v * 9 + 2], 5e-3, "T_10 of vertex " + v);
                Near(0.157696, t[v * 9 + 6], 5e-3, "T_20 of vertex " + v);
                Near(0.0, t[v * 9 + 1], 5e-3, "T_1-1 of vertex " + v);
            }
        }

        // White furnace: the closed-form transfer under constant light 1 relights to
        // exactly the albedo.
        private static void PrtRelightWhiteFurnace()
        {
            float[] transfer = { (float)(0.886227 / Math.PI), 0, (float)(1.023327 / Math.PI), 0, 0, 0,
                                 (float)(0.495416 / Math.PI), 0, 0 };
            var light = new float[27];
            for (int c = 0; c < 3; ++c)
                light[c * 9] = (float)(2.0 * SqrtPi);
            float[] albedo = { 0.2f, 0.5f, 0.9f };
            float[] rgb = Prt.RelightVertices(3, 1, transfer, 1, light, albedo);
            for (int c = 0; c < 3; ++c)
                Near(albedo[c], rgb[c], 2e-6, "channel " + c);
        }

        // Progress is reported from 0 to 1; returning false cancels with OPAL_ERROR_CANCELLED; a
        // managed exception in the callback cancels and comes back as the inner exception.
        private static void PrtBakeProgressAndCancel()
        {
            var settings = new PrtBakeSettings { Order = 2, RaysPerVertex = 64 };
            float first = -1, last = -1;
            settings.Progress = f =>
            {
                if (first < 0)
                    first = f;
                last = f;
                return true;
            };
            Prt.BakeDiffuse(FlatTriangle(), settings);
            Near(0.0, first, 0.0, "first progress");
            Near(1.0, last, 0.0, "last progress");
            settings.Progress = f => false;
            try
            {
                Prt.BakeDiffuse(FlatTriangle(), settings);
                Check.True(false, "a cancelled bake must throw");
            }
            catch (OpalException e)
            {
                Check.Equal(opal_result.OPAL_ERROR_CANCELLED, e.Result, "result");
            }
            settings.Progress = f => { throw new FormatException("boom"); };
            try
            {
                Prt.BakeDiffuse(FlatTriangle(), settings);
                Check.True(false, "a throwing callback must throw");
            }
            catch (InvalidOperationException e)
            {
                Check.True(e.InnerException is FormatException, "inner exception kept");
            }
        }

        // Probe visibility of an empty scene is the projection of a constant 1 (2 sqrt(pi), 0, ...)
        // at every node, and trilinear sampling reproduces it anywhere.
        private static unsafe void PrtProbesUnoccluded()
        {
            var grid = new opal_prt_probe_grid_info();
            for (int a = 0; a < 3; ++a)
            {
                grid.cell_size[a] = 1.0f;
                grid.count[a] = 2;
            }
            grid.order = 3;
            float[] nodes = Prt.BakeProbes(null, grid, 256, 1);
            Check.Equal(8 * 9, nodes.Length, "8 nodes x 9 coefficients");
            for (int n = 0; n < 8; ++n)
                Near(2.0 * SqrtPi, nodes[n * 9], 1e-5, "node " + n + " l_00");
            float[] sample = Prt.SampleProbes(nodes, grid, 0.25f, 0.5f, 0.75f);
            Near(2.0 * SqrtPi, sample[0], 1e-5, "sampled l_00");
        }

        // CPCA (Sloan, Hall, Hart & Snyder 2003): with N = D the squared reconstruction error is
        // 0 and the reconstruction equals the input; with N = 0 (VQ) and one cluster it is the
        // scatter about the mean.
        private static void CpcaFullRankIsExact()
        {
            const int samples = 60, dim = 6;
            var x = new float[samples * dim];
            for (int i = 0; i < x.Length; ++i)
                x[i] = (float)Math.Sin(0.91 * i) * (1 + i % dim);
            CpcaResult full = Cpca.Compress(x, samples, dim, 3, dim, 5, 7);
            Near(0.0, full.TotalError, 1e-6, "total error at N = D");
            float[] back = full.Reconstruct();
            for (int i = 0; i < x.Length; ++i)
                Near(x[i], back[i], 1e-4, "element " + i);
            CpcaResult vq = Cpca.Compress(x, samples, dim, 1, 0, 0, 7);
            double scatter = 0;
            for (int d = 0; d < dim; ++d)
            {
                double mean = 0;
                for (int s = 0; s < samples; ++s)
                    mean += x[s * dim + d];
                mean /= samples;
                for (int s = 0; s < samples; ++s)
                    scatter += (x[s * dim + d] - mean) * (x[s * dim + d] - mean);
            }
            Near(scatter, vq.TotalError, 1e-6 * scatter, "one-cluster VQ error = scatter about the mean");
        }

        private static void PrtBadInputThrowsNamingTheArgument()
        {
            try
            {
                Prt.BakeDiffuse(FlatTriangle(), new PrtBakeSettings { Order = 9 });
                Check.True(false, "order 9 must throw");
            }
            catch (OpalException e)
            {
                Check.Equal(opal_result.OPAL_ERROR_INVALID_ARGUMENT, e.Result, "result");
                Check.Contains("order", e.NativeMessage, "message");
            }
        }

        // The lobe factors G_l = (e+1) integral_0^1 t^e P_l(t) dt: for e = 1 they are the
        // normalised clamped cosine A_l / A_0 = 1, 2/3, 1/4, 0.
        private static void GlossyLobeOfExponentOne()
        {
            float[] g = Prt.GlossyLobe(4, 1.0f);
            Check.Equal(4, g.Length, "4 bands");
            Near(1.0, g[0], 1e-6, "G_0");
            Near(2.0 / 3.0, g[1], 1e-6, "G_1");
            Near(0.25, g[2], 1e-6, "G_2");
            Near(0.0, g[3], 1e-6, "G_3");
        }

        // Glossy transfer of an unoccluded point facing +z is the hemisphere matrix H(+z):
        // H_00 = integral over the upper hemisphere of y_00^2 = 1/2, H_10,00 = integral of
        // y_10 y_00 = sqrt(3)/4 (orthonormality restricted to a hemisphere).
        private static void GlossyBakeHemisphereMatrix()
        {
            var settings = new PrtGlossyBakeSettings
            {
                LightOrder = 2,
                TransferOrder = 2,
                Mode = opal_prt_bake_mode.OPAL_PRT_BAKE_MODE_UNSHADOWED,
                RaysPerVertex = 4096,
                Seed = 11,
            };
            float[] m = Prt.BakeGlossy(FlatTriangle(), settings);
            Check.Equal(3 * 16, m.Length, "3 vertices x 4 x 4");
            for (int v = 0; v < 3; ++v)
            {
                Near(0.5, m[v * 16 + 0], 1e-2, "H_00 of vertex " + v);
                Near(Math.Sqrt(3.0) / 4.0, m[v * 16 + 2 * 4 + 0], 1e-2, "H_(10,00) of vertex " + v);
            }
        }

        // A lighting object on the null backend: created from a bake, lit, rendered (the null
        // backend validates and draws nothing); the backend refuses to go while it lives; bad
        // lighting throws naming the element.
        private static void LightingOnTheNullBackend()
        {
            using (var context = new OpalContext())
            using (var backend = context.CreateNullBackend())
            {
                PrtMesh mesh = FlatTriangle();
                float[] transfer = Prt.BakeDiffuse(mesh, new PrtBakeSettings { Order = 3, RaysPerVertex = 64 });
                var data = new PrtLightingData { Positions = mesh.Positions, Indices = mesh.Indices, Order = 3, Channels = 1,
                                                 Transfer = transfer };
                using (var lighting = new OpalPrtLighting(backend, data))
                {
                    var light = new float[27];
                    light[0] = light[9] = light[18] = (float)(2.0 * SqrtPi);
                    lighting.SetSh(3, light);
                    var frame = opal_frame_desc.Create();
                    lighting.Render(ref frame, null, 1.5f);
                    var refused = Check.Throws<OpalException>(() => backend.Destroy(), "backend destroy with a live lighting");
                    Check.Equal(opal_result.OPAL_ERROR_INVALID_STATE, refused.Result, "destroy result");
                    light[13] = float.NaN;
                    var bad = Check.Throws<OpalException>(() => lighting.SetSh(3, light), "NaN lighting");
                    Check.Equal(opal_message_id.OPAL_MESSAGE_NOT_FINITE, bad.MessageId, "message id");
                    var wrong = new PrtLightingData { Positions = mesh.Positions, Indices = mesh.Indices, Order = 4, Channels = 1,
                                                      Transfer = transfer };
                    Check.Throws<OpalException>(() => new OpalPrtLighting(backend, wrong), "transfer of the wrong order");

                    // The host's own buffers (any non-zero handles on the null backend): accepted
                    // with a valid layout, refused by name with a misaligned stride.
                    var geometry = opal_prt_host_geometry.Create();
                    geometry.position_buffer = 7;
                    geometry.index_buffer = 8;
                    geometry.position_stride = 24;
                    geometry.index_type = (uint)opal_prt_index_type.OPAL_PRT_INDEX_TYPE_UINT16;
                    geometry.index_count = 3;
                    var hosted = new PrtLightingData { VertexCount = 3, Order = 3, Channels = 1, Transfer = transfer,
                                                       HostGeometry = geometry };
                    using (var fromHost = new OpalPrtLighting(backend, hosted))
                    {
                        fromHost.SetSh(3, new float[27]);
                        var hostFrame = opal_frame_desc.Create();
                        fromHost.Render(ref hostFrame);
                    }
                    geometry.position_stride = 14;
                    hosted.HostGeometry = geometry;
                    var stride = Check.Throws<OpalException>(() => new OpalPrtLighting(backend, hosted), "stride 14");
                    Check.True(stride.NativeMessage.Contains("position_stride"), "the message names the stride: " + stride.NativeMessage);
                }
                backend.Destroy();
            }
        }

        // .opalprt through the wrapper: a lossless save round-trips the transfer bit for bit (in
        // memory and through a file), hostile bytes give OPAL_ERROR_CORRUPT_DATA, and the loaded
        // asset becomes a lighting object on the null backend.
        private static void AssetRoundTripAndLighting()
        {
            PrtMesh mesh = FlatTriangle(new float[] { 0.2f, 0.4f, 0.6f, 0.2f, 0.4f, 0.6f, 0.2f, 0.4f, 0.6f });
            float[] transfer = Prt.BakeDiffuse(mesh, new PrtBakeSettings { Order = 3, RaysPerVertex = 64, Seed = 2 });
            using (var context = new OpalContext())
            {
                byte[] bytes;
                using (var asset = OpalPrtAsset.Create(context, mesh, transfer, 3, 1, opal_prt_bake_mode.OPAL_PRT_BAKE_MODE_SHADOWED))
                    bytes = asset.SaveMemory();
                using (var loaded = OpalPrtAsset.LoadMemory(context, bytes))
                {
                    float[] back = loaded.Transfer();
                    Check.Equal(transfer.Length, back.Length, "coefficients");
                    for (int i = 0; i < transfer.Length; ++i)
                        Check.Equal(transfer[i], back[i], "lossless coefficient " + i);
                    string path = System.IO.Path.Combine(System.IO.Path.GetTempPath(), "opal_csharp_test.opalprt");
                    loaded.SaveFile(path);
                    using (var fromFile = OpalPrtAsset.LoadFile(context, path))
                        Check.Equal(3u, fromFile.Describe().mesh.vertex_count, "vertices from the file");
                    System.IO.File.Delete(path);
                    using (var backend = context.CreateNullBackend())
                    {
                        using (var lighting = loaded.CreateLighting(backend))
                        {
                            var light = new float[27];
                            light[0] = light[9] = light[18] = (float)(2.0 * SqrtPi);
                            lighting.SetSh(3, light);
                            var frame = opal_frame_desc.Create();
                            lighting.Render(ref frame);
                        }
                        var geometry = opal_prt_host_geometry.Create();
                        geometry.position_buffer = geometry.index_buffer = 5;
                        geometry.position_stride = 12;
                        geometry.index_count = 3;
                        using (var lighting = loaded.CreateLighting(backend, null, geometry))
                            lighting.SetSh(3, new float[27]);
                        geometry.index_count = 4;
                        var count = Check.Throws<OpalException>(() => loaded.CreateLighting(backend, null, geometry), "4 indices");
                        Check.True(count.NativeMessage.Contains("index_count"), "the message names index_count: " + count.NativeMessage);
                    }
                }
                bytes[bytes.Length / 2] ^= 0xFF;
                var corrupt = Check.Throws<OpalException>(() => OpalPrtAsset.LoadMemory(context, bytes), "a flipped byte");
                Check.Equal(opal_result.OPAL_ERROR_CORRUPT_DATA, corrupt.Result, "result");
                var missing = Check.Throws<OpalException>(() => OpalPrtAsset.LoadFile(context, "/nonexistent/x.opalprt"),
                                                          "a missing file");
                Check.Equal(opal_result.OPAL_ERROR_IO, missing.Result, "result");
            }
        }

        public static void Register()
        {
            Harness.Test("sh_wrapper_projection_rotation", ShWrapperProjectionAndRotation);
            Harness.Test("prt_bake_unshadowed_closed_form", PrtBakeUnshadowedClosedForm);
            Harness.Test("prt_relight_white_furnace", PrtRelightWhiteFurnace);
            Harness.Test("prt_bake_progress_cancel", PrtBakeProgressAndCancel);
            Harness.Test("prt_probes_unoccluded", PrtProbesUnoccluded);
            Harness.Test("cpca_full_rank_exact", CpcaFullRankIsExact);
            Harness.Test("prt_bad_input", PrtBadInputThrowsNamingTheArgument);
            Harness.Test("glossy_lobe_exponent_one", GlossyLobeOfExponentOne);
            Harness.Test("glossy_bake_hemisphere_matrix", GlossyBakeHemisphereMatrix);
            Harness.Test("prt_lighting_null_backend", LightingOnTheNullBackend);
            Harness.Test("prt_asset_round_trip_and_lighting", AssetRoundTripAndLighting);
        }
    }
}
