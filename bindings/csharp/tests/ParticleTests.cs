// ParticleTests.cs — the ParticleFX wrapper (OpalParticles.cs) against known answers of the
// spherical-billboard model (Umenhoffer, Szirmay-Kalos & Szijarto, Graphics Interface 2006).
using System;
using Opal.Native;

namespace Opal.Tests
{
    public static class ParticleTests
    {
        private static ParticleRay AlongZ(float x, float y, float sceneDepth)
        {
            return new ParticleRay { OriginX = x, OriginY = y, DirectionZ = -1.0f, SceneDepth = sceneDepth };
        }

        // The centre ray (1 - e^(-2 tau r)), the radial profile, outside the silhouette (0) and
        // fully occluded (0, never negative) through the wrapper.
        private static void OpacityProperties()
        {
            var desc = ParticleOptics.DefaultDesc();
            var unit = new ParticleSphere { Z = -5.0f, Radius = 1.0f, Density = 1.0f };
            float inf = float.PositiveInfinity;
            float[] alpha = ParticleOptics.Opacity(desc, unit, new[] { AlongZ(0, 0, inf), AlongZ(0.5f, 0, inf),
                                                                        AlongZ(1.2f, 0, inf) });
            Check.Near(0.864665, alpha[0], 1e-5, "centre, tau = r = 1");
            Check.Near(0.579380, alpha[1], 1e-5, "radial profile: d = 0.5");
            Check.Equal(0.0f, alpha[2], "outside the silhouette");
            var smoke = new ParticleSphere { Z = -5.0f, Radius = 1.0f, Density = 0.4f };
            float[] occluded = ParticleOptics.Opacity(desc, smoke, new[] { AlongZ(0, 0, 3.0f) });
            Check.Equal(0.0f, occluded[0], "fully occluded is 0, not -0.4918");
        }

        // Sorting matters: red A (near, alpha 0.5) over blue B (far, alpha 0.5) on black gives
        // (0.5, 0, 0.25), whatever order the array holds them in.
        private static void SortingMatters()
        {
            var desc = ParticleOptics.DefaultDesc();
            double tau = -Math.Log(0.5) / 2.0;  // alpha 0.5 on the centre ray of a unit sphere
            var near = new ParticleSphere { Z = -4.0f, Radius = 1.0f, Density = (float)tau, EmissionR = 1.0f };
            var far = new ParticleSphere { Z = -8.0f, Radius = 1.0f, Density = (float)tau, EmissionB = 1.0f };
            float[] rgba = ParticleOptics.ShadeRays(desc, new[] { near, far }, new[] { AlongZ(0, 0, float.PositiveInfinity) });
            Check.Near(0.5, rgba[0], 1e-5, "red");
            Check.Near(0.0, rgba[1], 1e-6, "green");
            Check.Near(0.25, rgba[2], 1e-5, "blue");
            Check.Near(0.75, rgba[3], 1e-5, "alpha");
        }

        // Phase values, black-body chromaticity and depth linearisation.
        private static void PhaseBlackbodyAndDepth()
        {
            float[] cs = ParticleOptics.Phase(opal_particle_phase_function.OPAL_PARTICLE_PHASE_FUNCTION_CORNETTE_SHANKS,
                                              0.5f, new[] { 1.0f });
            Check.Near(0.636620, cs[0], 1e-5, "phase: CS(1, 0.5) = 2/pi");
            float[] hg = ParticleOptics.Phase(opal_particle_phase_function.OPAL_PARTICLE_PHASE_FUNCTION_HENYEY_GREENSTEIN,
                                              0.0f, new[] { 0.3f });
            Check.Near(0.079577, hg[0], 1e-5, "phase: HG(., 0) = 1/(4 pi)");
            float[] xy2500 = ParticleOptics.BlackbodyChromaticity(2500.0f);
            float[] xy3200 = ParticleOptics.BlackbodyChromaticity(3200.0f);
            Check.Near(0.476, xy2500[0], 0.005, "black body: x(2500 K)");
            Check.Near(0.414, xy2500[1], 0.005, "black body: y(2500 K)");
            Check.Near(0.423, xy3200[0], 0.005, "black body: x(3200 K)");
            Check.Near(0.399, xy3200[1], 0.005, "black body: y(3200 K)");
            float[] table = ParticleOptics.BlackbodyTable(opal_particle_blackbody_scale.OPAL_PARTICLE_BLACKBODY_SCALE_MAX_CHANNEL,
                                                          8, 2500.0f, 3200.0f);
            for (int i = 0; i < 8; ++i)
                Check.True(table[3 * i] > table[3 * i + 1] && table[3 * i + 1] > table[3 * i + 2], "R > G > B at texel " + i);
            var depth = opal_particle_depth_desc.Create();
            depth.near_plane = 0.1f;
            depth.far_plane = 100.0f;
            depth.clip_depth = (uint)opal_clip_depth.OPAL_CLIP_DEPTH_ZERO_TO_ONE;
            float[] view = ParticleOptics.LinearizeDepth(depth, new[] { 0.986701f });
            Check.Near(7.0, view[0], 2e-3, "depth: D3D [0, 1] depth 0.986701 is 7");
            var bad = Check.Throws<OpalException>(() => ParticleOptics.BlackbodyChromaticity(float.NaN), "NaN kelvin");
            Check.Equal(opal_result.OPAL_ERROR_INVALID_ARGUMENT, bad.Result, "NaN result");
        }

        // Ballistic motion under gravity without drag follows x0 + v0 t + g t^2 / 2 (the
        // integrator is exact for constant acceleration), over many substeps.
        private static void BallisticSystem()
        {
            using (var context = new OpalContext())
            {
                var dynamics = OpalParticleSystem.DefaultDynamics();
                dynamics.drag = 0.0f;
                var desc = OpalParticleSystem.DefaultDesc();
                desc.capacity = 4;
                desc.thread_count = 1;
                using (var system = new OpalParticleSystem(context, desc, dynamics))
                {
                    system.Spawn(new[] { 1.0f, 2.0f, 3.0f }, new[] { 0.5f, 4.0f, -1.0f }, 0.25f, 0.4f);
                    for (int i = 0; i < 30; ++i)
                        system.Step(1.0f / 30.0f);
                    ParticleSnapshot s = system.Snapshot();
                    Check.Equal(1, s.Count, "one particle");
                    Check.Near(1.0, s.Time, 1e-5, "time");
                    Check.Near(1.5, s.PositionX[0], 1e-4, "x = 1 + 0.5 t");
                    Check.Near(2.0 + 4.0 - 0.5 * 9.81, s.PositionY[0], 1e-4, "y = 2 + 4 t - g t^2 / 2");
                    Check.Near(2.0, s.PositionZ[0], 1e-4, "z = 3 - t");
                    Check.Near(4.0 - 9.81, s.VelocityY[0], 1e-4, "vy = 4 - g t");
                    var bad = Check.Throws<OpalException>(() => system.Step(float.NaN), "NaN dt");
                    Check.Equal(opal_result.OPAL_ERROR_INVALID_ARGUMENT, bad.Result, "NaN dt result");
                }
            }
        }

        // The explosion preset has the paper's layers (dust 16, fire 135, smoke 112 at count scale
        // 1), its kinds, and draws through the renderer on the null backend.
        private static void ExplosionPreset()
        {
            using (var context = new OpalContext())
            using (var backend = context.CreateNullBackend())
            {
                OpalParticleSystem[] layers = OpalParticleSystem.CreateExplosion(context, 0, 0, 0);
                try
                {
                    int[] expected = { 16, 135, 112 };
                    using (var renderer = new OpalParticleRenderer(backend))
                    {
                        for (int i = 0; i < 3; ++i)
                        {
                            layers[i].Step(1.5f);
                            ParticleSnapshot s = layers[i].Snapshot();
                            Check.Equal(expected[i], s.Capacity, "capacity of layer " + i);
                            Check.True(s.Count > 0 && s.Count <= expected[i], "particles of layer " + i + ": " + s.Count);
                            Check.Equal(i == 1 ? opal_particle_kind.OPAL_PARTICLE_KIND_FIRE : opal_particle_kind.OPAL_PARTICLE_KIND_SCATTERING,
                                        s.Kind, "kind of layer " + i);
                            var frame = opal_frame_desc.Create();
                            renderer.Render(ref frame, layers[i], OpalParticleRenderer.DefaultDraw());
                            uint[] order = layers[i].SortBackToFront(new float[] { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -10, 1 });
                            Check.Equal(s.Count, order.Length, "sorted indices of layer " + i);
                        }
                    }
                }
                finally
                {
                    foreach (var layer in layers)
                        layer.Dispose();
                }
            }
        }

        // Detail volumes and the heat shimmer through the renderer on the null backend: host
        // texels and procedural volumes are taken, bad ones refused with the argument named, and
        // fire with heat followed by the shimmer draws.
        private static void DetailAndHeat()
        {
            using (var context = new OpalContext())
            using (var backend = context.CreateNullBackend())
            {
                OpalParticleSystem[] layers = OpalParticleSystem.CreateExplosion(context, 0, 0, 0);
                try
                {
                    using (var renderer = new OpalParticleRenderer(backend))
                    {
                        var texels = new float[4 * 4 * 3 * 3];
                        for (int i = 0; i < texels.Length; ++i)
                            texels[i] = (i % 3 == 0) ? 1.0f : 0.5f;
                        renderer.SetDetailVolume(4, 4, 3, 3, texels);
                        // A flipbook of 3 frames, 2 across: the atlas has room for 2 x 2.
                        var atlas = new float[4 * 4 * 4 * 3];
                        var short_atlas = Check.Throws<OpalException>(() => renderer.SetDetailVolume(4, 4, 3, 3, texels, 2), "atlas too small");
                        Check.True(short_atlas.Message.Contains("desc->value_count"), "the message names desc->value_count: " + short_atlas.Message);
                        renderer.SetDetailVolume(4, 4, 3, 3, atlas, 2);
                        renderer.SetProceduralDetailVolume(7, 16, 16, 8);
                        var bad = Check.Throws<OpalException>(() => renderer.SetDetailVolume(4, 4, 3, 2, texels), "2 channels");
                        Check.Equal(opal_result.OPAL_ERROR_INVALID_ARGUMENT, bad.Result, "2 channels result");
                        Check.True(bad.Message.Contains("desc->channels"), "the message names desc->channels: " + bad.Message);
                        texels[5] = float.NaN;
                        var nan = Check.Throws<OpalException>(() => renderer.SetDetailVolume(4, 4, 3, 3, texels), "NaN texel");
                        Check.True(nan.Message.Contains("desc->texels[5]"), "the message names the texel: " + nan.Message);

                        layers[1].Step(0.8f);
                        var frame = opal_frame_desc.Create();
                        var draw = OpalParticleRenderer.DefaultDraw();
                        draw.detail_mode = (uint)opal_particle_detail_mode.OPAL_PARTICLE_DETAIL_MODE_VOLUME;
                        draw.detail_opacity = 0.8f;
                        draw.detail_temperature = 400.0f;
                        draw.heat_weight = 1.0f;
                        renderer.Render(ref frame, layers[1], draw);
                        draw.kind = (uint)opal_particle_kind.OPAL_PARTICLE_KIND_HEAT;
                        renderer.Render(ref frame, layers[1], draw);
                        renderer.ApplyHeatShimmer(ref frame, 3.0f);
                        var negative = Check.Throws<OpalException>(() => renderer.ApplyHeatShimmer(ref frame, -1.0f), "negative strength");
                        Check.True(negative.Message.Contains("desc->strength"), "the message names desc->strength: " + negative.Message);
                        // Smoke cannot write heat.
                        draw.kind = (uint)opal_particle_kind.OPAL_PARTICLE_KIND_SCATTERING;
                        layers[2].Step(0.8f);
                        var smoke = Check.Throws<OpalException>(() => renderer.Render(ref frame, layers[2], draw), "smoke with heat");
                        Check.True(smoke.Message.Contains("desc->heat_weight"), "the message names desc->heat_weight: " + smoke.Message);
                    }
                }
                finally
                {
                    foreach (var layer in layers)
                        layer.Dispose();
                }
            }
        }

        // The host's own texture as the detail volume on the null backend (which reads nothing):
        // taken with a handle and a size, refused with the field named otherwise, and the
        // renderer draws with it and after SetDetailVolume replaced it.
        private static void HostDetailTexture()
        {
            using (var context = new OpalContext())
            using (var backend = context.CreateNullBackend())
            {
                OpalParticleSystem[] layers = OpalParticleSystem.CreateExplosion(context, 0, 0, 0);
                try
                {
                    using (var renderer = new OpalParticleRenderer(backend))
                    {
                        renderer.SetDetailTexture(glTexture: 3, width: 8, height: 8, depth: 4);
                        var frame = opal_frame_desc.Create();
                        var draw = OpalParticleRenderer.DefaultDraw();
                        draw.detail_mode = (uint)opal_particle_detail_mode.OPAL_PARTICLE_DETAIL_MODE_VOLUME;
                        draw.detail_opacity = 0.8f;
                        layers[2].Step(0.8f);
                        renderer.Render(ref frame, layers[2], draw);
                        var none = Check.Throws<OpalException>(() => renderer.SetDetailTexture(width: 8, height: 8, depth: 4), "no handle");
                        Check.Equal(opal_result.OPAL_ERROR_INVALID_ARGUMENT, none.Result, "no handle result");
                        Check.True(none.Message.Contains("desc->gl_texture"), "the message names desc->gl_texture: " + none.Message);
                        var flat = Check.Throws<OpalException>(() => renderer.SetDetailTexture(vkImage: 9, width: 8, height: 8), "depth 0");
                        Check.True(flat.Message.Contains("desc->depth"), "the message names desc->depth: " + flat.Message);
                        Check.Throws<ArgumentOutOfRangeException>(() => renderer.SetDetailTexture(glTexture: 3, width: -1), "negative width");
                        renderer.SetProceduralDetailVolume(2);
                        renderer.Render(ref frame, layers[2], draw);
                    }
                }
                finally
                {
                    foreach (var layer in layers)
                        layer.Dispose();
                }
            }
        }

        public static void Register()
        {
            Harness.Test("particle_host_detail_texture", HostDetailTexture);
            Harness.Test("particle_detail_volume_and_heat_shimmer", DetailAndHeat);
            Harness.Test("particle_system_ballistic", BallisticSystem);
            Harness.Test("particle_explosion_preset_and_renderer", ExplosionPreset);
            Harness.Test("particle_opacity_centre_profile_outside_occluded", OpacityProperties);
            Harness.Test("particle_sorting_matters", SortingMatters);
            Harness.Test("particle_phase_blackbody_depth", PhaseBlackbodyAndDepth);
        }
    }
}
