//! Procedural sky elements for cube maps (S2; thesis §3.9, method 2, figs 3.18–3.22).
//!
//! The thesis's algorithm: every texel of the six faces gets a unit direction `u` ([`cube`] states
//! the face order, orientation and texel centres once); a stack of *elements* each returns a colour
//! `c` and an opacity `a` for `u`, and each is blended over what the stack has so far by eq. 3.8,
//! `cp = a·c + (1 − a)·cp`, starting from `cp = 0`. Here every element is one operator: `sky` (the
//! gradient, opacity 1, so it starts the stack), then any chain of `sun` and `clouds` nodes, each
//! of which blends over its input cube. The alpha channel composites the same way
//! (`a_out = a + (1 − a)·a_in`, as the `blend` operator does), so a sky stays opaque.
//!
//! Every element is a small struct built from the operator's parameter lanes with a pure
//! `colour(u) -> [r, g, b, a]` (the [`SkyElement`] trait), painted by [`paint`] with
//! `ctx.par.rows` over the `6·n` rows of the cube; each texel depends only on its own direction,
//! so the result does not depend on the thread count. Each element recomputes the texel's
//! direction (a square root and three divisions) instead of reading it from a cached direction
//! cube, which would cost 12 bytes of memory per texel and another allocation.
//!
//! Alternative rejected: one fused "sky" operator carrying every element's parameters. Separate
//! nodes make several cloud layers (fig 3.22 needs them) and a sky without a sun free, at the cost
//! of one extra pass over the cube per element, small next to the fBm of a cloud layer.

pub mod cube;

use crate::exec::ExecError;
use crate::field::{Field, Value, ValueType};
use crate::par::{Cancelled, Par};

use super::def::{InferCtx, Inferred, OpCtx, Params, TypeError, rows};
use cube::{azimuth_elevation, dot, texel_direction};

pub fn infer_sky(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let size = ctx.size()?;
    if size.dims != 2 || size.width() != size.height() {
        return Err(TypeError::NotSquare);
    }
    Ok(Inferred::new(ValueType::cube(size.width(), 4), 16))
}

pub fn infer_same_cube(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let t = ctx.input(0)?;
    Ok(Inferred::new(ValueType::cube(t.shape.width(), 4), 32))
}

/// Clouds cost the direction and blend of the other elements plus the fBm's octaves (the same
/// per-octave weight as the `perlin` generator).
pub fn infer_clouds(ctx: &InferCtx<'_>) -> Result<Inferred, TypeError> {
    let mut inferred = infer_same_cube(ctx)?;
    let octaves = ctx.params.get(2).map_or(1, |&o| o as u64);
    // Eight hashed lattice corners per octave and texel (measured by the `fuel` bench).
    inferred.work_per_sample += 16 * octaves;
    Ok(inferred)
}

/// Eq. 3.8 for one value: `a·c + (1 − a)·cp`. Exact at the ends: `a = 0` returns `cp` and `a = 1`
/// returns `c`, bit for bit (for finite values).
#[inline]
pub fn blend(a: f32, c: f32, cp: f32) -> f32 {
    a * c + (1.0 - a) * cp
}

/// One element of the sky stack: a colour and an opacity for each unit direction.
pub trait SkyElement: Sync {
    /// `[r, g, b, a]` seen in the unit direction `u`; `a` in `[0, 1]`.
    fn colour(&self, u: [f32; 3]) -> [f32; 4];
}

/// Blends `element` over every texel of `cube` (an `n × n × 6` RGBA field) by eq. 3.8: colour
/// `a·c + (1 − a)·cp`, alpha `a + (1 − a)·a_p`; texels where `a = 0` are left untouched. Rows are
/// independent, so any thread count gives the same bits. A field that is not RGBA is left as is.
pub fn paint(cube: &mut Field, par: &Par<'_>, element: &impl SkyElement) -> Result<(), Cancelled> {
    // Without `fast`, one loop for every element, calling it through a `dyn` reference.
    #[cfg(not(feature = "fast"))]
    let element: &dyn SkyElement = element;
    paint_with(cube, par, element)
}

fn paint_with<E: SkyElement + ?Sized>(
    cube: &mut Field,
    par: &Par<'_>,
    element: &E,
) -> Result<(), Cancelled> {
    let shape = cube.shape();
    let n = shape.width();
    if shape.channels != 4 || n == 0 {
        return Ok(());
    }
    let row_len = shape.row_len();
    rows(par, cube.data_mut(), row_len, |r, row| {
        let (face, y) = (r / n as usize, (r % n as usize) as u32);
        for (x, px) in row.chunks_exact_mut(4).enumerate() {
            let [cr, cg, cb, a] = element.colour(texel_direction(face, x as u32, y, n));
            // Eq. 3.8 with a = 0 keeps the texel; skipping it keeps even the sign of a zero.
            if a == 0.0 {
                continue;
            }
            px[0] = blend(a, cr, px[0]);
            px[1] = blend(a, cg, px[1]);
            px[2] = blend(a, cb, px[2]);
            px[3] = blend(a, 1.0, px[3]);
        }
    })
}

/// The sky gradient (fig 3.19).
///
/// With `γ` the angle between `u` and the sun and `t = γ/π` (0 at the sun, ½ at 90°, 1 opposite),
/// the sky colour runs from `start` to `base` over `t ∈ [0, ½]` and from `base` to `end` over
/// `[½, 1]`, smoothstep-shaped so that the colours meet without a crease. Toward the horizon the
/// horizon colour takes over with weight `w = (1 − u_y)^exponent` (1 at the horizon, falling
/// faster the larger the exponent), blended by eq. 3.8. Below the horizon the ground is the
/// horizon colour, darkening toward the nadir by the same law mirrored (`(1 + u_y)^exponent`) to
/// [`GROUND_NADIR`] of itself: continuous across the horizon, and it reads as distant hazy land.
/// Opacity 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkyGradient {
    pub horizon: [f32; 3],
    pub start: [f32; 3],
    pub base: [f32; 3],
    pub end: [f32; 3],
    /// Unit vector toward the sun.
    pub sun: [f32; 3],
    pub exponent: f32,
}

/// The brightness of the ground at the nadir, as a fraction of the horizon colour.
pub const GROUND_NADIR: f32 = 0.5;

impl SkyGradient {
    /// From the `sky` operator's lanes: horizon, start, base, end (RGBA each; alpha unused),
    /// azimuth, elevation (turns), exponent.
    pub fn from_params(lanes: &[f32]) -> Self {
        let mut p = Params::new(lanes);
        let rgb = |c: [f32; 4]| [c[0], c[1], c[2]];
        let (horizon, start, base, end) =
            (rgb(p.rgba()), rgb(p.rgba()), rgb(p.rgba()), rgb(p.rgba()));
        let (azimuth, elevation) = (p.f32(), p.f32());
        SkyGradient {
            horizon,
            start,
            base,
            end,
            sun: azimuth_elevation(azimuth, elevation),
            exponent: p.f32(),
        }
    }

    /// The sky's colour above the horizon before the horizon colour is blended in.
    pub fn sky_colour(&self, u: [f32; 3]) -> [f32; 3] {
        let t = angle_between(u, self.sun) * core::f32::consts::FRAC_1_PI;
        let (from, to, f) = if t < 0.5 {
            (self.start, self.base, 2.0 * t)
        } else {
            (self.base, self.end, 2.0 * t - 1.0)
        };
        let w = f * f * (3.0 - 2.0 * f);
        core::array::from_fn(|c| blend(w, to[c], from[c]))
    }
}

impl SkyElement for SkyGradient {
    fn colour(&self, u: [f32; 3]) -> [f32; 4] {
        let h = self.horizon;
        if u[1] >= 0.0 {
            let sky = self.sky_colour(u);
            let w = pow01(1.0 - u[1].min(1.0), self.exponent);
            [
                blend(w, h[0], sky[0]),
                blend(w, h[1], sky[1]),
                blend(w, h[2], sky[2]),
                1.0,
            ]
        } else {
            let w = pow01(1.0 + u[1].max(-1.0), self.exponent);
            let shade = blend(w, 1.0, GROUND_NADIR);
            [h[0] * shade, h[1] * shade, h[2] * shade, 1.0]
        }
    }
}

/// The sun (fig 3.20): a disc of solid angle `Ω` and a glow around it, in one colour.
///
/// With `θ` the angle between `u` and the sun direction `s`, computed as `2·asin(|u − s|/2)` (exact
/// near the sun, where `acos(u·s)` loses half its digits), the disc's angular radius is `θ₀` with
/// `cos θ₀ = 1 − Ω/2π`, i.e. `θ₀ = 2·asin(√(Ω/4π))`. Inside it the disc's opacity is
/// `1 − (θ/θ₀)^edge`: 1 at the centre, 0 at the rim, and the larger the edge exponent the flatter
/// the disc and the sharper its rim (an exponent of 0 leaves only the glow). The glow reaches to
/// the angular radius `G` (from the centre) with opacity `GLOW_PEAK·(1 − θ/G)³`, a soft halo that
/// is brightest against the disc. The disc is composited over its glow, and the colour's alpha
/// scales both: `a = colour.a · (disc + (1 − disc)·glow)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sun {
    /// Unit vector toward the sun.
    pub direction: [f32; 3],
    /// Angular radius of the disc, radians.
    pub radius: f32,
    pub colour: [f32; 4],
    pub edge: f32,
    /// Angular radius of the glow, radians.
    pub glow: f32,
    /// A little below the cosine of the larger of the two radii: directions whose dot product with
    /// the sun is smaller are outside both.
    pub cos_reach: f32,
}

/// Opacity of the glow at the sun's centre.
pub const GLOW_PEAK: f32 = 0.75;

impl Sun {
    /// From the `sun` operator's lanes: azimuth, elevation (turns), size (steradians), colour
    /// (RGBA), edge exponent, glow radius (radians).
    pub fn from_params(lanes: &[f32]) -> Self {
        let mut p = Params::new(lanes);
        let (azimuth, elevation, size) = (p.f32(), p.f32(), p.f32());
        let (colour, edge, glow) = (p.rgba(), p.f32(), p.f32());
        let half_chord = libm::sqrtf(size.max(0.0) / (4.0 * core::f32::consts::PI));
        let radius = 2.0 * libm::asinf(half_chord.min(1.0));
        let reach = radius.max(glow);
        Sun {
            direction: azimuth_elevation(azimuth, elevation),
            radius,
            colour,
            edge,
            glow,
            cos_reach: if reach >= core::f32::consts::PI {
                -2.0
            } else {
                libm::cosf(reach) - 1e-3
            },
        }
    }

    /// The opacity of the sun's shape (before the colour's alpha) in the unit direction `u`.
    pub fn shape(&self, u: [f32; 3]) -> f32 {
        // Most of the sky is beyond the disc and the glow: a dot product rules it out before the
        // arcsine. The margin keeps the test conservative, so the result is the same as without it.
        if dot(u, self.direction) < self.cos_reach {
            return 0.0;
        }
        self.shape_at_angle(angle_between(u, self.direction))
    }

    /// The opacity of the sun's shape at the angle `theta` (radians) from its centre.
    pub fn shape_at_angle(&self, theta: f32) -> f32 {
        let disc = if theta < self.radius {
            1.0 - pow01(theta / self.radius, self.edge)
        } else {
            0.0
        };
        let glow = if theta < self.glow {
            let g = 1.0 - theta / self.glow;
            GLOW_PEAK * (g * g * g)
        } else {
            0.0
        };
        disc + (1.0 - disc) * glow
    }
}

impl SkyElement for Sun {
    fn colour(&self, u: [f32; 3]) -> [f32; 4] {
        let c = self.colour;
        [c[0], c[1], c[2], c[3] * self.shape(u)]
    }
}

/// `x^k` for `x ∈ [0, 1]` and `k ≥ 0`, as `2^(k·log₂ x)`, with `x^0 = 1` (also for `x = 0`) and
/// `1^k = 1` exactly. libm's `powf` costs about 50 ns with its care for every sign and overflow
/// case; this is about 13 ns, and the weights it computes need no more than a few ulps.
#[inline]
pub fn pow01(x: f32, k: f32) -> f32 {
    if k == 0.0 {
        return 1.0;
    }
    libm::exp2f(k * libm::log2f(x))
}

/// The angle between two unit vectors, `2·asin(|a − b|/2)`: accurate near 0 and π alike, where
/// `acos(a·b)` loses half its digits.
#[inline]
pub fn angle_between(a: [f32; 3], b: [f32; 3]) -> f32 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    2.0 * libm::asinf((0.5 * libm::sqrtf(dot(d, d))).min(1.0))
}

/// Period of the cloud plane in lattice cells of octave 0. Large, so that no repetition is visible:
/// at frequency 2 the pattern repeats every 128 cloud heights, below 0.5° of elevation, where the
/// horizon fade has already hidden the layer.
pub const CLOUD_PERIOD: u32 = 256;

/// A cloud layer (figs 3.21–3.22): Perlin fBm on an infinite plane one unit above the viewer.
///
/// A direction with `u_y > 0` hits the plane at `(u_x, u_z)/u_y`; scaled by the frequency (lattice
/// cells of octave 0 per cloud height) and wrapped into the noise's period it is the fBm's input,
/// and `v = clamp(amplitude·fbm, −1, 1)`. Coverage `c` lowers the threshold the noise must exceed,
/// `τ = 1 − c·(2 + 1/density)`, and above it the opacity rises with the density,
/// `clamp(density·(v − τ), 0, 1)`: coverage 0 is a clear sky exactly (`τ = 1`), coverage 1 is
/// overcast exactly (`density·(v − τ) ≥ 1`), and a higher density gives thicker clouds with harder
/// edges. Toward the horizon the hit point runs away and neighbouring texels sample unrelated noise
/// (aliasing, fig 3.22 left), so the opacity is multiplied by `smoothstep(0, fade, u_y)`: the layer
/// fades in over the band of `u_y = sin(elevation)` from 0 to `fade` (fig 3.22 right). The colour's
/// alpha scales the opacity; a density of 0 gives no clouds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CloudLayer {
    pub seed: u32,
    pub frequency: f32,
    pub octaves: u32,
    pub persistence: f32,
    pub amplitude: f32,
    pub density: f32,
    pub coverage: f32,
    pub colour: [f32; 4],
    pub fade: f32,
}

impl CloudLayer {
    /// From the `clouds` operator's lanes: seed, frequency, octaves, persistence, amplitude,
    /// density, coverage, colour (RGBA), fade.
    pub fn from_params(lanes: &[f32]) -> Self {
        let mut p = Params::new(lanes);
        CloudLayer {
            seed: p.u32(),
            frequency: p.f32(),
            octaves: p.u32(),
            persistence: p.f32(),
            amplitude: p.f32(),
            density: p.f32(),
            coverage: p.f32(),
            colour: p.rgba(),
            fade: p.f32(),
        }
    }

    /// The layer's opacity in direction `u` (before the colour's alpha), with `fbm(seed, octaves,
    /// persistence, pos, period)` as the noise ([`crate::ops::perlin_point`] when run).
    pub fn opacity_with(
        &self,
        u: [f32; 3],
        fbm: impl Fn(u32, u32, f32, [f32; 3], u32) -> f32,
    ) -> f32 {
        if u[1] <= 0.0 || self.density <= 0.0 || self.coverage <= 0.0 {
            return 0.0;
        }
        let fade = if u[1] >= self.fade {
            1.0
        } else {
            let f = u[1] / self.fade;
            f * f * (3.0 - 2.0 * f)
        };
        let threshold = 1.0 - self.coverage * (2.0 + 1.0 / self.density);
        let scale = self.frequency / u[1];
        let period = CLOUD_PERIOD as f32;
        let wrap = |v: f32| v - period * libm::floorf(v / period);
        let pos = [wrap(u[0] * scale), wrap(u[2] * scale), 0.0];
        let v = (self.amplitude
            * fbm(self.seed, self.octaves, self.persistence, pos, CLOUD_PERIOD))
        .clamp(-1.0, 1.0);
        (self.density * (v - threshold)).clamp(0.0, 1.0) * fade
    }
}

/// The clouds' noise: [`super::perlin_point`] in the argument order `opacity_with` takes.
pub(crate) fn cloud_fbm(
    seed: u32,
    octaves: u32,
    persistence: f32,
    pos: [f32; 3],
    period: u32,
) -> f32 {
    super::perlin_point(seed, period, octaves, persistence, pos)
}

impl SkyElement for CloudLayer {
    fn colour(&self, u: [f32; 3]) -> [f32; 4] {
        let c = self.colour;
        let a = self.opacity_with(u, cloud_fbm);
        [c[0], c[1], c[2], c[3] * a]
    }
}

/// Sky gradient (S2, §3.9, fig 3.19): a cube map with faces of the size register's `n × n`, every
/// texel [`SkyGradient`]'s colour (start near the sun, base between, end opposite, the horizon
/// colour weighted `(1 − u_y)^exponent` near the horizon, darkened ground below), alpha 1.
pub fn run_sky(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let element = SkyGradient::from_params(ctx.params);
    let mut out = ctx.alloc_out()?;
    paint(&mut out, &ctx.par, &element)?;
    Ok(ctx.wrap(out))
}

/// Sun (S2, §3.9, fig 3.20): blends [`Sun`] over the input cube by eq. 3.8, `cp = a·c + (1 − a)·cp`
/// with `a = colour.a·(disc + (1 − disc)·glow)`, disc `1 − (θ/θ₀)^edge` inside
/// `cos θ₀ = 1 − Ω/2π`, glow `GLOW_PEAK·(1 − θ/G)³`.
pub fn run_sun(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let element = Sun::from_params(ctx.params);
    let mut out = ctx.take_field(0)?;
    paint(&mut out, &ctx.par, &element)?;
    Ok(ctx.wrap(out))
}

/// Cloud layer (S2, §3.9, figs 3.21–3.22): blends [`CloudLayer`] over the input cube by eq. 3.8,
/// with opacity `clamp(density·(clamp(A·fbm(f·(u_x, u_z)/u_y), −1, 1) − τ), 0, 1)·smoothstep(0,
/// fade, u_y)`, `τ = 1 − coverage·(2 + 1/density)`, fBm from [`crate::ops::perlin_point`].
pub fn run_clouds(ctx: &mut OpCtx<'_>) -> Result<Value, ExecError> {
    let element = CloudLayer::from_params(ctx.params);
    let mut out = ctx.take_field(0)?;
    if element.coverage > 0.0 && element.density > 0.0 && element.colour[3] > 0.0 {
        paint(&mut out, &ctx.par, &element)?;
    }
    Ok(ctx.wrap(out))
}

#[cfg(test)]
mod tests;
