// OpalParticles.cs — the idiomatic C# layer of ParticleFX (opal_particles.h) over the generated
// P/Invoke declarations: managed arrays in and out, OpalException on any error (with Opal's
// message naming the argument). Threading and lifetime are those of the C functions: every call
// here blocks, pins its arrays for the duration of the call only, and keeps nothing.

using System;
using System.Runtime.InteropServices;
using Opal.Native;

namespace Opal
{
    /// <summary>One spherical particle in view space (opal_particle_sphere_optics).</summary>
    public struct ParticleSphere
    {
        public float X, Y, Z;
        public float Radius;
        /// <summary>tau, extinction per view unit.</summary>
        public float Density;
        public float Albedo;
        public float PhaseG;
        public float EmissionR, EmissionG, EmissionB;
    }

    /// <summary>One pixel ray in view space (opal_particle_ray); SceneDepth = +infinity: no geometry.</summary>
    public struct ParticleRay
    {
        public float OriginX, OriginY, OriginZ;
        public float DirectionX, DirectionY, DirectionZ;
        public float SceneDepth;
    }

    /// <summary>The OPTICS section of opal_particles.h: the per-particle model on the CPU
    /// (spherical billboards), phase functions, black-body colours and depth linearisation.
    /// Pure functions; thread-safe.</summary>
    public static unsafe class ParticleOptics
    {
        /// <summary>opal_particle_optics_desc with its defaults (paper rays, rim-fade density,
        /// Henyey-Greenstein, sorted, no near plane, no light).</summary>
        public static opal_particle_optics_desc DefaultDesc()
        {
            var desc = opal_particle_optics_desc.Create();
            OpalException.Check(OpalNative.opal_particle_optics_desc_defaults_sized(&desc, (uint)Marshal.SizeOf(typeof(opal_particle_optics_desc))), "opal_particle_optics_desc_defaults");
            return desc;
        }

        private static opal_particle_sphere_optics ToNative(ParticleSphere p)
        {
            var n = new opal_particle_sphere_optics();
            n.center[0] = p.X;
            n.center[1] = p.Y;
            n.center[2] = p.Z;
            n.radius = p.Radius;
            n.density = p.Density;
            n.albedo = p.Albedo;
            n.phase_g = p.PhaseG;
            n.emission[0] = p.EmissionR;
            n.emission[1] = p.EmissionG;
            n.emission[2] = p.EmissionB;
            return n;
        }

        private static opal_particle_ray[] ToNative(ParticleRay[] rays)
        {
            if (rays == null)
                throw new ArgumentNullException("rays");
            var result = new opal_particle_ray[rays.Length];
            fixed (opal_particle_ray* out0 = result)
            {
                for (int i = 0; i < rays.Length; ++i)
                {
                    opal_particle_ray* r = out0 + i;  // fixed buffers are written through a pinned element
                    r->origin[0] = rays[i].OriginX;
                    r->origin[1] = rays[i].OriginY;
                    r->origin[2] = rays[i].OriginZ;
                    r->direction[0] = rays[i].DirectionX;
                    r->direction[1] = rays[i].DirectionY;
                    r->direction[2] = rays[i].DirectionZ;
                    r->scene_depth = rays[i].SceneDepth;
                }
            }
            return result;
        }

        /// <summary>opal_particle_opacity: alpha of one particle along each ray.</summary>
        public static float[] Opacity(opal_particle_optics_desc desc, ParticleSphere particle, ParticleRay[] rays)
        {
            opal_particle_ray[] native = ToNative(rays);
            var alphas = new float[Math.Max(1, native.Length)];
            opal_particle_sphere_optics p = ToNative(particle);
            fixed (opal_particle_ray* r = native)
            fixed (float* a = alphas)
                OpalException.Check(OpalNative.opal_particle_opacity(&desc, &p, r, (uint)native.Length, a),
                                    "opal_particle_opacity");
            return native.Length == 0 ? new float[0] : alphas;
        }

        /// <summary>opal_particle_shade_rays: the back-to-front composite of `particles` along
        /// each ray, as premultiplied RGBA (4 floats per ray). A CPU reference renderer, loaded
        /// from libopal_reference (OpalNative.ReferenceLibraryName), which a game does not ship.</summary>
        public static float[] ShadeRays(opal_particle_optics_desc desc, ParticleSphere[] particles, ParticleRay[] rays)
        {
            if (particles == null)
                throw new ArgumentNullException("particles");
            var native = new opal_particle_sphere_optics[Math.Max(1, particles.Length)];
            for (int i = 0; i < particles.Length; ++i)
                native[i] = ToNative(particles[i]);
            opal_particle_ray[] nativeRays = ToNative(rays);
            var rgba = new float[4 * Math.Max(1, nativeRays.Length)];
            fixed (opal_particle_sphere_optics* p = native)
            fixed (opal_particle_ray* r = nativeRays)
            fixed (float* o = rgba)
                OpalException.Check(OpalNative.opal_particle_shade_rays(&desc, p, (uint)particles.Length, r,
                                                                       (uint)nativeRays.Length, o),
                                    "opal_particle_shade_rays");
            return rgba;
        }

        /// <summary>opal_particle_phase_evaluate for each cosine.</summary>
        public static float[] Phase(opal_particle_phase_function function, float g, float[] cosTheta)
        {
            if (cosTheta == null)
                throw new ArgumentNullException("cosTheta");
            var result = new float[Math.Max(1, cosTheta.Length)];
            fixed (float* c = cosTheta)
            fixed (float* o = result)
                OpalException.Check(OpalNative.opal_particle_phase_evaluate((uint)function, g, c, (uint)cosTheta.Length, o),
                                    "opal_particle_phase_evaluate");
            return result;
        }

        /// <summary>opal_particle_blackbody_xyz: chromaticity (x, y) of a black body.</summary>
        public static float[] BlackbodyChromaticity(float kelvin)
        {
            var xy = new float[2];
            fixed (float* o = xy)
                OpalException.Check(OpalNative.opal_particle_blackbody_xyz(kelvin, null, o), "opal_particle_blackbody_xyz");
            return xy;
        }

        /// <summary>opal_particle_blackbody_table: `texels` linear sRGB colours (3 floats each)
        /// from minKelvin to maxKelvin, scaled as `scale` says.</summary>
        public static float[] BlackbodyTable(opal_particle_blackbody_scale scale, int texels, float minKelvin,
                                             float maxKelvin)
        {
            var desc = opal_particle_blackbody_table_desc.Create();
            desc.scale = (uint)scale;
            desc.texel_count = (uint)texels;
            desc.min_temperature = minKelvin;
            desc.max_temperature = maxKelvin;
            var rgb = new float[Math.Max(3, 3 * texels)];
            fixed (float* o = rgb)
                OpalException.Check(OpalNative.opal_particle_blackbody_table(&desc, o, (uint)rgb.Length),
                                    "opal_particle_blackbody_table");
            return rgb;
        }

        /// <summary>opal_particle_depth_linearize: stored depths to view-space depths.</summary>
        public static float[] LinearizeDepth(opal_particle_depth_desc desc, float[] depths)
        {
            if (depths == null)
                throw new ArgumentNullException("depths");
            var result = new float[Math.Max(1, depths.Length)];
            fixed (float* d = depths)
            fixed (float* o = result)
                OpalException.Check(OpalNative.opal_particle_depth_linearize(&desc, d, (uint)depths.Length, o),
                                    "opal_particle_depth_linearize");
            return result;
        }
    }
}

namespace Opal
{
    public sealed class OpalParticleSystemHandle : OpalChildHandle
    {
        protected override opal_result DestroyNative(IntPtr native)
        {
            return OpalNative.opal_particle_system_destroy(native);
        }
    }

    /// <summary>A copy of a system's live particles (opal_particle_system_get_view), one array
    /// per attribute.</summary>
    public sealed class ParticleSnapshot
    {
        public int Count;
        public int Capacity;
        public opal_particle_kind Kind;
        public double Time;
        public float[] PositionX, PositionY, PositionZ, VelocityX, VelocityY, VelocityZ;
        public float[] Radius, Extinction, Albedo, Temperature, Age, Lifetime;
        public uint[] Id;
    }

    /// <summary>A deterministic CPU particle system (opal_particle_system_*), owned by its
    /// context. Externally synchronised; Dispose it before the context.</summary>
    public sealed unsafe class OpalParticleSystem : IDisposable
    {
        private readonly OpalParticleSystemHandle _handle;

        private OpalParticleSystem(OpalParticleSystemHandle handle)
        {
            _handle = handle;
        }

        /// <summary>opal_particle_system_create with `desc` (start from DefaultDesc()) and the
        /// given dynamics, or the defaults when null.</summary>
        public OpalParticleSystem(OpalContext context, opal_particle_system_desc desc, opal_particle_dynamics? dynamics = null)
        {
            if (context == null)
                throw new ArgumentNullException("context");
            opal_particle_dynamics d = dynamics ?? default(opal_particle_dynamics);
            if (dynamics.HasValue)
                desc.dynamics = (IntPtr)(&d);
            opal_particle_system_desc* pd = &desc;
            _handle = OpalChildHandle.Create<OpalParticleSystemHandle>(context.Handle, "opal_particle_system_create",
                                                                       (IntPtr c, out IntPtr o) =>
                                                                       {
                                                                           IntPtr raw;
                                                                           var r = OpalNative.opal_particle_system_create(c, pd, &raw);
                                                                           o = raw;
                                                                           return r;
                                                                       });
        }

        public static opal_particle_system_desc DefaultDesc()
        {
            var desc = opal_particle_system_desc.Create();
            OpalException.Check(OpalNative.opal_particle_system_desc_defaults_sized(&desc, (uint)Marshal.SizeOf(typeof(opal_particle_system_desc))), "opal_particle_system_desc_defaults");
            return desc;
        }

        public static opal_particle_dynamics DefaultDynamics()
        {
            var dynamics = opal_particle_dynamics.Create();
            OpalException.Check(OpalNative.opal_particle_dynamics_defaults_sized(&dynamics, (uint)Marshal.SizeOf(typeof(opal_particle_dynamics))), "opal_particle_dynamics_defaults");
            return dynamics;
        }

        public static opal_particle_emitter_desc DefaultEmitter()
        {
            var desc = opal_particle_emitter_desc.Create();
            OpalException.Check(OpalNative.opal_particle_emitter_desc_defaults_sized(&desc, (uint)Marshal.SizeOf(typeof(opal_particle_emitter_desc))), "opal_particle_emitter_desc_defaults");
            return desc;
        }

        /// <summary>opal_particle_explosion_create: the paper's dust, fire and smoke systems, in
        /// opal_particle_explosion_layer order.</summary>
        public static OpalParticleSystem[] CreateExplosion(OpalContext context, float x, float y, float z,
                                                           float countScale = 1.0f, ulong seed = 0)
        {
            if (context == null)
                throw new ArgumentNullException("context");
            var desc = opal_particle_explosion_desc.Create();
            OpalException.Check(OpalNative.opal_particle_explosion_desc_defaults_sized(&desc, (uint)Marshal.SizeOf(typeof(opal_particle_explosion_desc))), "opal_particle_explosion_desc_defaults");
            desc.position[0] = x;
            desc.position[1] = y;
            desc.position[2] = z;
            desc.count_scale = countScale;
            desc.seed = seed;
            var raw = new IntPtr[3];
            using (var use = new HandleUse(context.Handle, "OpalContext"))
            {
                fixed (IntPtr* o = raw)
                    OpalException.Check(OpalNative.opal_particle_explosion_create(use.Raw, &desc, o, 3),
                                        "opal_particle_explosion_create");
            }
            var systems = new OpalParticleSystem[3];
            for (int i = 0; i < 3; ++i)
                systems[i] = new OpalParticleSystem(OpalChildHandle.Adopt<OpalParticleSystemHandle>(context.Handle, raw[i]));
            return systems;
        }

        internal OpalParticleSystemHandle Handle
        {
            get { return _handle; }
        }

        /// <summary>opal_particle_system_add_emitter; returns the emitter's index.</summary>
        public int AddEmitter(opal_particle_emitter_desc emitter)
        {
            using (var use = new HandleUse(_handle, "OpalParticleSystem"))
            {
                uint index = 0;
                OpalException.Check(OpalNative.opal_particle_system_add_emitter(use.Raw, &emitter, &index),
                                    "opal_particle_system_add_emitter");
                return (int)index;
            }
        }

        /// <summary>opal_particle_system_spawn: appends particles at the given positions and
        /// velocities (3 floats each, xyz interleaved) with `radius` and `extinction`; the other
        /// attributes take their defaults. Returns the index of the first new particle.</summary>
        public int Spawn(float[] positions, float[] velocities, float radius, float extinction)
        {
            if (positions == null || positions.Length % 3 != 0)
                throw new ArgumentException("positions must hold 3 floats per particle", "positions");
            int n = positions.Length / 3;
            if (velocities != null && velocities.Length != positions.Length)
                throw new ArgumentException("velocities must match positions", "velocities");
            var px = new float[Math.Max(1, n)]; var py = new float[Math.Max(1, n)]; var pz = new float[Math.Max(1, n)];
            var vx = new float[Math.Max(1, n)]; var vy = new float[Math.Max(1, n)]; var vz = new float[Math.Max(1, n)];
            var r = new float[Math.Max(1, n)]; var t = new float[Math.Max(1, n)];
            for (int i = 0; i < n; ++i)
            {
                px[i] = positions[3 * i]; py[i] = positions[3 * i + 1]; pz[i] = positions[3 * i + 2];
                if (velocities != null)
                {
                    vx[i] = velocities[3 * i]; vy[i] = velocities[3 * i + 1]; vz[i] = velocities[3 * i + 2];
                }
                r[i] = radius;
                t[i] = extinction;
            }
            var data = opal_particle_data.Create();
            uint first = 0;
            using (var use = new HandleUse(_handle, "OpalParticleSystem"))
            fixed (float* fpx = px) fixed (float* fpy = py) fixed (float* fpz = pz)
            fixed (float* fvx = vx) fixed (float* fvy = vy) fixed (float* fvz = vz)
            fixed (float* fr = r) fixed (float* ft = t)
            {
                data.position_x = (IntPtr)fpx; data.position_y = (IntPtr)fpy; data.position_z = (IntPtr)fpz;
                data.velocity_x = (IntPtr)fvx; data.velocity_y = (IntPtr)fvy; data.velocity_z = (IntPtr)fvz;
                data.radius = (IntPtr)fr;
                data.extinction = (IntPtr)ft;
                OpalException.Check(OpalNative.opal_particle_system_spawn(use.Raw, &data, (uint)n, &first),
                                    "opal_particle_system_spawn");
            }
            return (int)first;
        }

        /// <summary>opal_particle_system_step: advances the system by dt seconds.</summary>
        public void Step(float dt)
        {
            using (var use = new HandleUse(_handle, "OpalParticleSystem"))
                OpalException.Check(OpalNative.opal_particle_system_step(use.Raw, dt), "opal_particle_system_step");
        }

        /// <summary>The raw view (pointers valid until the next call that changes the system).</summary>
        internal opal_particle_view View()
        {
            var view = opal_particle_view.Create();
            using (var use = new HandleUse(_handle, "OpalParticleSystem"))
                OpalException.Check(OpalNative.opal_particle_system_get_view(use.Raw, &view), "opal_particle_system_get_view");
            return view;
        }

        private static float[] Copy(IntPtr source, int count)
        {
            var result = new float[count];
            if (count > 0)
                System.Runtime.InteropServices.Marshal.Copy(source, result, 0, count);
            return result;
        }

        /// <summary>Copies the live particles out.</summary>
        public ParticleSnapshot Snapshot()
        {
            opal_particle_view v = View();
            int n = (int)v.count;
            var s = new ParticleSnapshot
            {
                Count = n,
                Capacity = (int)v.capacity,
                Kind = (opal_particle_kind)v.kind,
                Time = v.time,
                PositionX = Copy(v.position_x, n), PositionY = Copy(v.position_y, n), PositionZ = Copy(v.position_z, n),
                VelocityX = Copy(v.velocity_x, n), VelocityY = Copy(v.velocity_y, n), VelocityZ = Copy(v.velocity_z, n),
                Radius = Copy(v.radius, n), Extinction = Copy(v.extinction, n), Albedo = Copy(v.albedo, n),
                Temperature = Copy(v.temperature, n), Age = Copy(v.age, n), Lifetime = Copy(v.lifetime, n),
                Id = new uint[n],
            };
            for (int i = 0; i < n; ++i)
                s.Id[i] = ((uint*)v.id)[i];
            return s;
        }

        /// <summary>opal_particle_system_sort_back_to_front: the live particles' indices,
        /// farthest first, for a world-to-view matrix (column-major float[16]).</summary>
        public uint[] SortBackToFront(float[] viewMatrix)
        {
            if (viewMatrix == null || viewMatrix.Length != 16)
                throw new ArgumentException("viewMatrix must hold 16 floats", "viewMatrix");
            using (var use = new HandleUse(_handle, "OpalParticleSystem"))
            {
                var view = opal_particle_view.Create();
                OpalException.Check(OpalNative.opal_particle_system_get_view(use.Raw, &view), "opal_particle_system_get_view");
                var order = new uint[Math.Max(1, (int)view.count)];
                fixed (float* m = viewMatrix)
                fixed (uint* o = order)
                    OpalException.Check(OpalNative.opal_particle_system_sort_back_to_front(use.Raw, m, o, (uint)order.Length),
                                        "opal_particle_system_sort_back_to_front");
                if (view.count == 0)
                    return new uint[0];
                return order;
            }
        }

        public void Dispose()
        {
            _handle.Dispose();
        }
    }

    public sealed class OpalParticleRendererHandle : OpalChildHandle
    {
        protected override opal_result DestroyNative(IntPtr native)
        {
            return OpalNative.opal_particle_renderer_destroy(native);
        }
    }

    /// <summary>Draws particle systems as spherical billboards into the host's targets
    /// (opal_particle_renderer_*). Externally synchronised with its backend's context; Dispose
    /// it before the backend.</summary>
    public sealed unsafe class OpalParticleRenderer : IDisposable
    {
        private readonly OpalParticleRendererHandle _handle;

        /// <summary>opal_particle_renderer_create with the defaults of a zeroed desc.</summary>
        public OpalParticleRenderer(OpalBackend backend)
        {
            if (backend == null)
                throw new ArgumentNullException("backend");
            var desc = opal_particle_renderer_desc.Create();
            opal_particle_renderer_desc* d = &desc;
            _handle = OpalChildHandle.Create<OpalParticleRendererHandle>(backend.Handle, "opal_particle_renderer_create",
                                                                         (IntPtr b, out IntPtr o) =>
                                                                         {
                                                                             IntPtr raw;
                                                                             var r = OpalNative.opal_particle_renderer_create(b, d, &raw);
                                                                             o = raw;
                                                                             return r;
                                                                         });
        }

        public static opal_particle_draw_desc DefaultDraw()
        {
            var desc = opal_particle_draw_desc.Create();
            OpalException.Check(OpalNative.opal_particle_draw_desc_defaults_sized(&desc, (uint)Marshal.SizeOf(typeof(opal_particle_draw_desc))), "opal_particle_draw_desc_defaults");
            return desc;
        }

        /// <summary>opal_particle_renderer_render of `system`'s live particles with the settings
        /// of `draw` (start from DefaultDraw(); its count and arrays, detail_phase included, are
        /// filled here from the system's view, and kind from the system unless `draw` says
        /// HEAT).</summary>
        public void Render(ref opal_frame_desc frame, OpalParticleSystem system, opal_particle_draw_desc draw)
        {
            if (system == null)
                throw new ArgumentNullException("system");
            using (var use = new HandleUse(_handle, "OpalParticleRenderer"))
            using (var owner = new HandleUse(system.Handle, "OpalParticleSystem"))
            {
                var view = opal_particle_view.Create();
                OpalException.Check(OpalNative.opal_particle_system_get_view(owner.Raw, &view), "opal_particle_system_get_view");
                draw.count = view.count;
                // The system's kind, unless the caller draws it as invisible hot gas (HEAT).
                if (draw.kind != (uint)opal_particle_kind.OPAL_PARTICLE_KIND_HEAT)
                    draw.kind = view.kind;
                draw.detail_phase = view.detail_phase;
                draw.position_x = view.position_x;
                draw.position_y = view.position_y;
                draw.position_z = view.position_z;
                draw.radius = view.radius;
                draw.extinction = view.extinction;
                draw.albedo = view.albedo;
                draw.temperature = view.temperature;
                fixed (opal_frame_desc* f = &frame)
                    OpalException.Check(OpalNative.opal_particle_renderer_render(use.Raw, f, &draw), "opal_particle_renderer_render");
            }
        }

        /// <summary>opal_particle_renderer_set_detail_volume with the host's texels: `channels`
        /// (1: v; 3: v, heat x, heat y) floats per texel, `depth` slices of `height` rows of
        /// `width` texels, or with framesX > 0 a flipbook of framesX frames across (see
        /// opal_particles.h, DETAIL VOLUME).</summary>
        public void SetDetailVolume(int width, int height, int depth, int channels, float[] texels, int framesX = 0)
        {
            if (texels == null)
                throw new ArgumentNullException("texels");
            if (width < 0 || height < 0 || depth < 0 || channels < 0 || framesX < 0)
                throw new ArgumentOutOfRangeException("width", "sizes must not be negative");
            var desc = opal_particle_detail_volume_desc.Create();
            OpalException.Check(OpalNative.opal_particle_detail_volume_desc_defaults_sized(&desc, (uint)Marshal.SizeOf(typeof(opal_particle_detail_volume_desc))),
                                "opal_particle_detail_volume_desc_defaults");
            desc.width = (uint)width;
            desc.height = (uint)height;
            desc.depth = (uint)depth;
            desc.channels = (uint)channels;
            desc.frames_x = (uint)framesX;
            desc.value_count = (uint)texels.Length;
            using (var use = new HandleUse(_handle, "OpalParticleRenderer"))
            fixed (float* t = texels)
            {
                desc.texels = (IntPtr)t;
                OpalException.Check(OpalNative.opal_particle_renderer_set_detail_volume(use.Raw, &desc),
                                    "opal_particle_renderer_set_detail_volume");
            }
        }

        /// <summary>opal_particle_renderer_set_detail_volume with a procedural volume (all sizes 0:
        /// the creation size, 64 x 64 x 32).</summary>
        public void SetProceduralDetailVolume(ulong seed, int width = 0, int height = 0, int depth = 0)
        {
            if (width < 0 || height < 0 || depth < 0)
                throw new ArgumentOutOfRangeException("width", "sizes must not be negative");
            var desc = opal_particle_detail_volume_desc.Create();
            OpalException.Check(OpalNative.opal_particle_detail_volume_desc_defaults_sized(&desc, (uint)Marshal.SizeOf(typeof(opal_particle_detail_volume_desc))),
                                "opal_particle_detail_volume_desc_defaults");
            desc.width = (uint)width;
            desc.height = (uint)height;
            desc.depth = (uint)depth;
            desc.seed = seed;
            using (var use = new HandleUse(_handle, "OpalParticleRenderer"))
                OpalException.Check(OpalNative.opal_particle_renderer_set_detail_volume(use.Raw, &desc),
                                    "opal_particle_renderer_set_detail_volume");
        }

        /// <summary>opal_particle_renderer_set_detail_texture: the renderer samples the host's own
        /// GPU 3D texture as its detail volume from now on (until SetDetailVolume or another
        /// SetDetailTexture). GL: glTexture (a GL_TEXTURE_3D name; the sizes 0 = as GL reports,
        /// else checked). Vulkan: vkImage, vkImageView, vkFormat (a VkFormat), vkLayout
        /// (SHADER_READ_ONLY_OPTIMAL or GENERAL) and the sizes, all required. The others stay 0.
        /// The texture stays the host's: keep it alive and of the same size while renders may
        /// use it (see opal_particles.h). On failure the previous volume stays.</summary>
        public void SetDetailTexture(ulong glTexture = 0, ulong vkImage = 0, ulong vkImageView = 0, int vkFormat = 0,
                                     int vkLayout = 0, int width = 0, int height = 0, int depth = 0)
        {
            if (width < 0 || height < 0 || depth < 0)
                throw new ArgumentOutOfRangeException("width", "sizes must not be negative");
            var desc = opal_particle_detail_texture_desc.Create();
            OpalException.Check(OpalNative.opal_particle_detail_texture_desc_defaults_sized(&desc, (uint)Marshal.SizeOf(typeof(opal_particle_detail_texture_desc))),
                                "opal_particle_detail_texture_desc_defaults");
            desc.gl_texture = glTexture;
            desc.vk_image = vkImage;
            desc.vk_image_view = vkImageView;
            desc.vk_format = vkFormat;
            desc.vk_layout = vkLayout;
            desc.width = (uint)width;
            desc.height = (uint)height;
            desc.depth = (uint)depth;
            using (var use = new HandleUse(_handle, "OpalParticleRenderer"))
                OpalException.Check(OpalNative.opal_particle_renderer_set_detail_texture(use.Raw, &desc),
                                    "opal_particle_renderer_set_detail_texture");
        }

        /// <summary>opal_particle_renderer_apply_heat_shimmer: distorts the frame's colour target by
        /// the heat written since the last shimmer, `strength` texels per unit of heat.</summary>
        public void ApplyHeatShimmer(ref opal_frame_desc frame, float strength = 4.0f)
        {
            var desc = opal_particle_heat_shimmer_desc.Create();
            OpalException.Check(OpalNative.opal_particle_heat_shimmer_desc_defaults_sized(&desc, (uint)Marshal.SizeOf(typeof(opal_particle_heat_shimmer_desc))),
                                "opal_particle_heat_shimmer_desc_defaults");
            desc.strength = strength;
            using (var use = new HandleUse(_handle, "OpalParticleRenderer"))
            fixed (opal_frame_desc* f = &frame)
                OpalException.Check(OpalNative.opal_particle_renderer_apply_heat_shimmer(use.Raw, f, &desc),
                                    "opal_particle_renderer_apply_heat_shimmer");
        }

        public void Dispose()
        {
            _handle.Dispose();
        }
    }
}
