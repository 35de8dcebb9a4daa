//! The OpenGL Programming Guide's lighting plates as ray-cast scenes, shaded by the crate.
//!
//! A plate is a few analytic surfaces seen through an orthographic view of eye space: x in
//! [-6, 6], y in [-4.5, 4.5], rays along -z from the viewer at infinity, which is also what
//! the lighting equation's infinite viewer assumes. Rendering has three stages, kept apart
//! so that the shading stage can be timed on its own:
//!
//! 1. [`cast`]: one ray per pixel center; the front-most hit gives an eye-space position, the
//!    exact normal and which side of the surface faces the viewer. Hits are grouped into
//!    structure-of-arrays [`PointSet`]s, one per object and side, because each object has
//!    its own material and so its own [`Shader`].
//! 2. [`shade_simd`] or [`shade_reference`]: the lighting equation for every hit, straight
//!    to RGBA8. The SIMD path hands each point set to the crate's slice driver
//!    ([`Shader::shade`]), which lights 8 points per batch and stores through the crate's
//!    `[[u8; 4]]` target; the reference path calls [`reference::shade`] per point and
//!    converts with [`rgba8`], the same rounding rule.
//! 3. [`compose`]: the fragment stage. Untextured hits write the lit color as is (no gamma
//!    or any other conversion, as OpenGL writes a framebuffer); textured hits apply
//!    `GL_MODULATE` and the color sum in 8-bit fixed point. Pixels without a hit are black.

use gl_lighting::{
    ColorControl, ColorOutput, Light, LightModel, LightingState, Material, Outputs, ShadeError,
    Shader, SoaPoints, StateError, reference, rgba8,
};
use glam::{Vec3, Vec4};

/// The image size of the Red Book plate, 4:3 like the view rectangle.
pub const DEFAULT_SIZE: (u32, u32) = (600, 450);

/// Half the width and half the height of the eye-space view rectangle.
const VIEW_HALF_WIDTH: f32 = 6.0;
const VIEW_HALF_HEIGHT: f32 = 4.5;

/// The color of a pixel that no ray hits.
pub const BACKGROUND: [u8; 4] = [0, 0, 0, 255];

/// A scene, selected on the command line by [`Plate::name`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Plate {
    /// The Red Book's `material.c`: 3 x 4 spheres, each row and column switching a material
    /// term on.
    Material,
    /// A spotlight and two attenuated positional lights over a floor of tilted tiles.
    Spot,
    /// A sphere cut open, its inside lit with the back material (two-sided lighting).
    TwoSided,
    /// Textured spheres: the specular highlight modulated by the texture (single color)
    /// against added after it (separate specular).
    SeparateSpecular,
}

impl Plate {
    /// Every plate, in the order of the usage message.
    pub const ALL: [Plate; 4] = [
        Plate::Material,
        Plate::Spot,
        Plate::TwoSided,
        Plate::SeparateSpecular,
    ];

    /// The name `--scene` takes.
    pub fn name(self) -> &'static str {
        match self {
            Plate::Material => "material",
            Plate::Spot => "spot",
            Plate::TwoSided => "two-sided",
            Plate::SeparateSpecular => "separate-specular",
        }
    }

    /// The plate called `name`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// Which implementation of the lighting equation shades the hits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Path {
    /// The scalar reference path, one point at a time.
    Reference,
    /// The 8-lane kernel through the slice drivers.
    Simd,
}

impl Path {
    /// Both paths.
    pub const ALL: [Path; 2] = [Path::Reference, Path::Simd];

    /// The name `--path` takes.
    pub fn name(self) -> &'static str {
        match self {
            Path::Reference => "reference",
            Path::Simd => "simd",
        }
    }

    /// The path called `name`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// The eye-space (x, y) of the center of pixel (i, j) of a `width` x `height` image; row 0
/// is the top.
pub fn pixel_center(i: u32, j: u32, width: u32, height: u32) -> (f32, f32) {
    let x = -VIEW_HALF_WIDTH + (i as f32 + 0.5) * (2.0 * VIEW_HALF_WIDTH) / width as f32;
    let y = VIEW_HALF_HEIGHT - (j as f32 + 0.5) * (2.0 * VIEW_HALF_HEIGHT) / height as f32;
    (x, y)
}

/// The hits of one object whose same side faces the viewer, in structure-of-arrays form.
#[derive(Clone, Debug, Default)]
pub struct PointSet {
    /// Index into [`Cast::states`].
    pub object: usize,
    /// The colors the fragment stage needs from the lighting stage, per point: the color sum,
    /// or the primary and the secondary color of a textured separate-specular object; of the
    /// back face where the back faces the viewer.
    pub selection: &'static [ColorOutput],
    /// The pixel of each point, as `j * width + i`.
    pub pixel: Vec<u32>,
    /// Eye-space positions, x, y and z.
    pub position: [Vec<f32>; 3],
    /// Eye-space normals, x, y and z: the outward normal of the surface in every case (with
    /// two-sided lighting, the back face is lit with its negation).
    pub normal: [Vec<f32>; 3],
    /// The `GL_MODULATE` texel of each point; empty for an untextured object.
    pub texel: Vec<[u8; 4]>,
}

impl PointSet {
    /// The number of points.
    pub fn len(&self) -> usize {
        self.pixel.len()
    }

    fn push(&mut self, pixel: u32, hit: &Hit) {
        self.pixel.push(pixel);
        for axis in 0..3 {
            self.position[axis].push(hit.position[axis]);
            self.normal[axis].push(hit.normal[axis]);
        }
        if let Some(texel) = hit.texel {
            self.texel.push(texel);
        }
    }

    fn points(&self) -> SoaPoints<'_> {
        let [px, py, pz] = &self.position;
        let [nx, ny, nz] = &self.normal;
        SoaPoints {
            position: [px, py, pz],
            normal: [nx, ny, nz],
            color: None,
        }
    }
}

/// A plate after ray casting: what the lighting stage needs, and nothing it computes.
#[derive(Clone, Debug)]
pub struct Cast {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The lighting state of each object: its material, the lights and the light model.
    pub states: Vec<LightingState>,
    /// The hits, grouped by object and by the side that faces the viewer. Every pixel is in
    /// at most one set; pixels in none show [`BACKGROUND`].
    pub sets: Vec<PointSet>,
}

impl Cast {
    /// The number of pixels that hit a surface, i.e. the points the lighting stage shades.
    pub fn lit_pixels(&self) -> usize {
        self.sets.iter().map(PointSet::len).sum()
    }

    /// One [`Shader`] per object, i.e. per material.
    pub fn shaders(&self) -> Result<Vec<Shader>, StateError> {
        self.states.iter().map(Shader::new).collect()
    }
}

/// The output of the lighting stage: for each point set, one RGBA8 buffer per color in its
/// [`PointSet::selection`].
#[derive(Clone, Debug, PartialEq)]
pub struct Colors {
    sets: Vec<Vec<Vec<[u8; 4]>>>,
}

impl Colors {
    /// Buffers of the right sizes for `cast`, allocated once so that shading can be timed
    /// without allocation.
    pub fn new(cast: &Cast) -> Self {
        let sets = cast
            .sets
            .iter()
            .map(|s| vec![vec![[0; 4]; s.len()]; s.selection.len()])
            .collect();
        Self { sets }
    }
}

/// What a ray finds.
struct Hit {
    object: usize,
    position: Vec3,
    normal: Vec3,
    /// The surface's back faces the viewer (its outward normal points away from +z).
    back_facing: bool,
    texel: Option<[u8; 4]>,
}

/// Casts one ray per pixel of a `width` x `height` image of `plate`.
pub fn cast(plate: Plate, width: u32, height: u32) -> Cast {
    let objects = match plate {
        Plate::Material => material::objects(),
        Plate::Spot => vec![(spot::state(), false)],
        Plate::TwoSided => vec![(two_sided::state(), false)],
        Plate::SeparateSpecular => separate_specular::objects(),
    };
    let states: Vec<LightingState> = objects.iter().map(|(s, _)| s.clone()).collect();
    // Sets 2k and 2k + 1 hold the front- and back-facing hits of object k.
    let mut sets: Vec<PointSet> = objects
        .iter()
        .enumerate()
        .flat_map(|(object, (state, textured))| {
            [false, true].map(|back| PointSet {
                object,
                selection: selection(state, *textured, back),
                ..PointSet::default()
            })
        })
        .collect();
    for j in 0..height {
        for i in 0..width {
            let (x, y) = pixel_center(i, j, width, height);
            let hit = match plate {
                Plate::Material => material::hit(x, y),
                Plate::Spot => spot::hit(x, y),
                Plate::TwoSided => two_sided::hit(x, y),
                Plate::SeparateSpecular => separate_specular::hit(x, y),
            };
            if let Some(hit) = hit {
                sets[2 * hit.object + usize::from(hit.back_facing)].push(j * width + i, &hit);
            }
        }
    }
    sets.retain(|s| s.len() > 0);
    Cast {
        width,
        height,
        states,
        sets,
    }
}

/// The colors a point set needs: see [`PointSet::selection`].
fn selection(state: &LightingState, textured: bool, back: bool) -> &'static [ColorOutput] {
    // Only a textured separate-specular object needs the two colors apart: untextured, the
    // color sum is what the pixel shows, and with single color the secondary is zero.
    let separate = textured && state.light_model.separate_specular();
    match (back, separate) {
        (false, false) => &[ColorOutput::Color],
        (true, false) => &[ColorOutput::BackColor],
        (false, true) => &[ColorOutput::Primary, ColorOutput::Secondary],
        (true, true) => &[ColorOutput::BackPrimary, ColorOutput::BackSecondary],
    }
}

/// The lighting stage on the SIMD path: each point set through [`Shader::shade`] with its
/// object's shader (`shaders` from [`Cast::shaders`]).
pub fn shade_simd(cast: &Cast, shaders: &[Shader], colors: &mut Colors) -> Result<(), ShadeError> {
    for (set, buffers) in cast.sets.iter().zip(colors.sets.iter_mut()) {
        // Each selected color into its own RGBA8 buffer, through the crate's `[[u8; 4]]`
        // target.
        let mut out = set
            .selection
            .iter()
            .zip(buffers.iter_mut())
            .fold(Outputs::new(), |out, (&which, buffer)| {
                out.with(which, buffer.as_mut_slice())
            });
        shaders[set.object].shade(&set.points(), &mut out)?;
    }
    Ok(())
}

/// The lighting stage on the reference path: [`reference::shade`] for each point, then
/// [`rgba8`].
pub fn shade_reference(cast: &Cast, colors: &mut Colors) {
    for (set, buffers) in cast.sets.iter().zip(colors.sets.iter_mut()) {
        let state = &cast.states[set.object];
        for k in 0..set.len() {
            let at = |v: &[Vec<f32>; 3]| Vec3::new(v[0][k], v[1][k], v[2][k]);
            let shaded = reference::shade(state, at(&set.position), at(&set.normal));
            for (which, buffer) in set.selection.iter().zip(buffers.iter_mut()) {
                buffer[k] = rgba8(reference_color(*which, &shaded));
            }
        }
    }
}

/// The reference path's counterpart of [`ColorOutput::select`].
fn reference_color(which: ColorOutput, shaded: &reference::Shaded) -> Vec4 {
    let face = match which {
        ColorOutput::Color | ColorOutput::Primary | ColorOutput::Secondary => shaded.front,
        _ => match shaded.back {
            Some(back) => back,
            // The kernel's back colors are zero without two-sided lighting.
            None => {
                return Vec4::ZERO;
            }
        },
    };
    match which {
        ColorOutput::Color | ColorOutput::BackColor => face.color,
        ColorOutput::Primary | ColorOutput::BackPrimary => face.primary,
        ColorOutput::Secondary | ColorOutput::BackSecondary => face.secondary,
        other => unimplemented!("an output the plates do not draw: {other:?}"),
    }
}

/// An RGBA8 image, rows from the top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` pixels, row by row.
    pub pixels: Vec<[u8; 4]>,
}

impl Image {
    /// The pixel in column `i`, row `j`.
    #[allow(dead_code)] // Used by tests/render.rs.
    pub fn pixel(&self, i: u32, j: u32) -> [u8; 4] {
        self.pixels[(j * self.width + i) as usize]
    }
}

/// The fragment stage: writes the lit colors into an image.
pub fn compose(cast: &Cast, colors: &Colors) -> Image {
    let mut pixels = vec![BACKGROUND; cast.width as usize * cast.height as usize];
    for (set, buffers) in cast.sets.iter().zip(&colors.sets) {
        for (k, &pixel) in set.pixel.iter().enumerate() {
            let lit = buffers[0][k];
            pixels[pixel as usize] = match set.texel.get(k) {
                None => lit,
                Some(&texel) => {
                    let modulated = modulate(texel, lit);
                    match buffers.get(1) {
                        Some(secondary) => color_sum(modulated, secondary[k]),
                        None => modulated,
                    }
                }
            };
        }
    }
    Image {
        width: cast.width,
        height: cast.height,
        pixels,
    }
}

/// `GL_MODULATE` in 8-bit fixed point: each channel is round(texel * color / 255), alpha
/// included. `(t c + 127) / 255` rounds to nearest exactly: t c / 255 never ends in exactly
/// one half because 255 is odd.
fn modulate(texel: [u8; 4], color: [u8; 4]) -> [u8; 4] {
    core::array::from_fn(|c| ((u32::from(texel[c]) * u32::from(color[c]) + 127) / 255) as u8)
}

/// The color sum after texturing: RGB plus the secondary color, saturated; alpha is the
/// primary's.
fn color_sum(primary: [u8; 4], secondary: [u8; 4]) -> [u8; 4] {
    let [r, g, b, a] = primary;
    [
        r.saturating_add(secondary[0]),
        g.saturating_add(secondary[1]),
        b.saturating_add(secondary[2]),
        a,
    ]
}

/// Casts, lights with `path` and composes `plate` at `width` x `height`.
#[allow(dead_code)] // Used by tests/render.rs.
pub fn render(
    plate: Plate,
    width: u32,
    height: u32,
    path: Path,
) -> Result<Image, Box<dyn std::error::Error>> {
    let cast = cast(plate, width, height);
    let mut colors = Colors::new(&cast);
    match path {
        Path::Reference => shade_reference(&cast, &mut colors),
        Path::Simd => shade_simd(&cast, &cast.shaders()?, &mut colors)?,
    }
    Ok(compose(&cast, &colors))
}

/// The front half of a sphere seen along -z: the offset (dx, dy, s) from the center to the
/// front-most point on the ray through (x, y), with s >= 0. Rays that graze the silhouette
/// hit.
fn sphere_offset(center: Vec3, radius: f32, x: f32, y: f32) -> Option<Vec3> {
    let (dx, dy) = (x - center.x, y - center.y);
    let s2 = radius * radius - (dx * dx + dy * dy);
    (s2 >= 0.0).then(|| Vec3::new(dx, dy, s2.sqrt()))
}

/// The unit-sphere hit of the first sphere in `centers` under (x, y); the normal is the
/// exact offset from the center.
fn unit_sphere_grid(centers: impl Iterator<Item = Vec3>, x: f32, y: f32) -> Option<(usize, Vec3)> {
    centers
        .enumerate()
        .find_map(|(k, c)| sphere_offset(c, 1.0, x, y).map(|offset| (k, offset)))
}

/// `material.c` of the OpenGL Programming Guide (chapter 5, Lighting).
pub mod material {
    use super::*;

    /// Sphere centers: columns left to right, rows top to bottom, all at z = -5.
    pub const COLUMNS_X: [f32; 4] = [-3.75, -1.25, 1.25, 3.75];
    /// See [`COLUMNS_X`].
    pub const ROWS_Y: [f32; 3] = [3.0, 0.0, -3.0];
    /// The eye-space z of every sphere center: in front of the eye.
    pub const CENTER_Z: f32 = -5.0;

    /// `light_position`: a directional light from above and in front.
    pub const LIGHT_POSITION: Vec4 = Vec4::new(0.0, 3.0, 2.0, 0.0);

    const NO_MAT: Vec4 = Vec4::new(0.0, 0.0, 0.0, 1.0);

    /// The material of the sphere in `row`, `column`.
    pub fn material(row: usize, column: usize) -> Material {
        // Rows: no ambient, ambient, colored ambient.
        let ambient = [
            NO_MAT,
            Vec4::new(0.7, 0.7, 0.7, 1.0),
            Vec4::new(0.8, 0.8, 0.2, 1.0),
        ];
        let specular = Vec4::new(1.0, 1.0, 1.0, 1.0);
        // Columns: diffuse only; specular with low and high shininess; emission.
        let (specular, shininess, emission) = match column {
            0 => (NO_MAT, 0.0, NO_MAT),
            1 => (specular, 5.0, NO_MAT),
            2 => (specular, 100.0, NO_MAT),
            _ => (NO_MAT, 0.0, Vec4::new(0.3, 0.2, 0.2, 0.0)),
        };
        Material {
            ambient: ambient[row],
            diffuse: Vec4::new(0.1, 0.5, 0.8, 1.0),
            specular,
            emission,
            shininess,
        }
    }

    /// The lighting state of the sphere in `row`, `column`.
    pub fn state(row: usize, column: usize) -> LightingState {
        LightingState {
            light_model: LightModel {
                ambient: Vec4::new(0.4, 0.4, 0.4, 1.0),
                local_viewer: false,
                ..LightModel::default()
            },
            material: material(row, column),
            lights: vec![Light {
                ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
                diffuse: Vec4::ONE,
                specular: Vec4::ONE,
                position: LIGHT_POSITION,
                ..Light::light0()
            }],
            ..LightingState::default()
        }
    }

    fn centers() -> impl Iterator<Item = Vec3> {
        ROWS_Y
            .into_iter()
            .flat_map(|y| COLUMNS_X.map(|x| Vec3::new(x, y, CENTER_Z)))
    }

    pub(super) fn objects() -> Vec<(LightingState, bool)> {
        (0..12).map(|k| (state(k / 4, k % 4), false)).collect()
    }

    pub(super) fn hit(x: f32, y: f32) -> Option<Hit> {
        let (object, normal) = unit_sphere_grid(centers(), x, y)?;
        let center = centers().nth(object)?;
        Some(Hit {
            object,
            position: center + normal,
            normal,
            back_facing: false,
            texel: None,
        })
    }
}

/// Spotlight and attenuation: a floor of small tiles, each tilted a little, lit by a
/// spotlight and two positional lights of different colors and attenuations.
pub mod spot {
    use super::*;

    /// The floor plane (tile centers) is z = -5; it covers the whole view.
    pub const FLOOR_Z: f32 = -5.0;
    /// Tile pitch in eye-space units: 24 x 18 tiles.
    pub const TILE: f32 = 0.5;
    /// The dark gap around each tile, on each side.
    pub const GROUT: f32 = 0.02;
    /// The largest tile slope, dz/dx or dz/dy.
    pub const MAX_SLOPE: f32 = 0.14;

    /// The warm white spotlight, from the upper left, aimed at the left of the floor.
    pub fn spotlight() -> Light {
        Light {
            diffuse: Vec4::new(1.0, 0.95, 0.8, 1.0),
            specular: Vec4::new(1.0, 0.95, 0.8, 1.0),
            position: Vec4::new(-3.0, 2.0, 1.0, 1.0),
            spot_direction: Vec3::new(1.0, -1.5, -6.0),
            spot_cutoff: 20.0,
            spot_exponent: 15.0,
            ..Light::default()
        }
    }

    /// A red light 3 units above the floor at (1.05, -2.05), quadratic falloff:
    /// att = 1 / (0.5 + 0.125 d²).
    pub fn red_light() -> Light {
        Light {
            diffuse: Vec4::new(1.0, 0.25, 0.15, 1.0),
            specular: Vec4::new(1.0, 0.25, 0.15, 1.0),
            position: Vec4::new(1.05, -2.05, -2.0, 1.0),
            constant_attenuation: 0.5,
            quadratic_attenuation: 0.125,
            ..Light::default()
        }
    }

    /// A blue light 2 units above the floor at (3.05, -3.05), linear falloff:
    /// att = 1 / (0.4 + 0.2 d).
    pub fn blue_light() -> Light {
        Light {
            diffuse: Vec4::new(0.2, 0.4, 1.0, 1.0),
            specular: Vec4::new(0.2, 0.4, 1.0, 1.0),
            position: Vec4::new(3.05, -3.05, -3.0, 1.0),
            constant_attenuation: 0.4,
            linear_attenuation: 0.2,
            ..Light::default()
        }
    }

    /// The floor's state: a light gray, slightly shiny material, dim scene ambient.
    pub fn state() -> LightingState {
        LightingState {
            light_model: LightModel {
                ambient: Vec4::new(0.1, 0.1, 0.1, 1.0),
                ..LightModel::default()
            },
            material: Material {
                ambient: Vec4::new(0.2, 0.2, 0.2, 1.0),
                diffuse: Vec4::new(0.8, 0.8, 0.8, 1.0),
                specular: Vec4::new(0.6, 0.6, 0.6, 1.0),
                emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
                shininess: 20.0,
            },
            lights: vec![spotlight(), red_light(), blue_light()],
            ..LightingState::default()
        }
    }

    /// The slope (dz/dx, dz/dy) of tile (ix, iy), from a hash of its index: each component
    /// is one of -MAX_SLOPE, -MAX_SLOPE/2, 0, MAX_SLOPE/2, MAX_SLOPE.
    pub fn slope(ix: u32, iy: u32) -> (f32, f32) {
        let mut h = ix.wrapping_mul(0x9E37_79B9) ^ iy.wrapping_mul(0x85EB_CA6B);
        h ^= h >> 15;
        h = h.wrapping_mul(0x2C1B_3C6D);
        h ^= h >> 12;
        let level = |bits: u32| ((bits % 5) as f32 - 2.0) * (MAX_SLOPE / 2.0);
        (level(h), level(h >> 8))
    }

    /// The index (column, row) of the tile under (x, y), or `None` in the grout.
    pub fn tile(x: f32, y: f32) -> Option<(u32, u32)> {
        let (u, v) = (x + VIEW_HALF_WIDTH, VIEW_HALF_HEIGHT - y);
        let (ix, iy) = ((u / TILE).floor(), (v / TILE).floor());
        let (fu, fv) = (u - ix * TILE, v - iy * TILE);
        let inside = |f: f32| (GROUT..=TILE - GROUT).contains(&f);
        (ix >= 0.0 && iy >= 0.0 && inside(fu) && inside(fv)).then_some((ix as u32, iy as u32))
    }

    pub(super) fn hit(x: f32, y: f32) -> Option<Hit> {
        let (ix, iy) = tile(x, y)?;
        let (gx, gy) = slope(ix, iy);
        // The tile is the plane z = FLOOR_Z + gx (x - x0) + gy (y - y0) through its center.
        let x0 = -VIEW_HALF_WIDTH + (ix as f32 + 0.5) * TILE;
        let y0 = VIEW_HALF_HEIGHT - (iy as f32 + 0.5) * TILE;
        let z = FLOOR_Z + gx * (x - x0) + gy * (y - y0);
        Some(Hit {
            object: 0,
            position: Vec3::new(x, y, z),
            normal: Vec3::new(-gx, -gy, 1.0).normalize(),
            back_facing: false,
            texel: None,
        })
    }
}

/// Two-sided lighting: a sphere with a cap cut away, so that its inside shows through the
/// opening. The outside is lit with the front material and the outward normal n, the inside
/// with the back material and -n.
pub mod two_sided {
    use super::*;

    /// The sphere's center and radius.
    pub const CENTER: Vec3 = Vec3::new(-0.95, 0.45, -10.0);
    /// See [`CENTER`].
    pub const RADIUS: f32 = 3.0;
    /// The cut: the points p of the sphere with (p - CENTER).CUT_AXIS > CUT_OFFSET are
    /// removed. The axis leans to the right and down, so the opening faces the viewer there.
    pub const CUT_AXIS: Vec3 = Vec3::new(0.6, -0.5, 1.0);
    /// See [`CUT_AXIS`].
    pub const CUT_OFFSET: f32 = 1.8;

    /// The light: light 0, directional, from the upper left and in front.
    pub const LIGHT_POSITION: Vec4 = Vec4::new(-1.0, 1.0, 2.0, 0.0);

    /// Gold outside (the Red Book `teapots.c` gold).
    pub fn front_material() -> Material {
        Material {
            ambient: Vec4::new(0.24725, 0.1995, 0.0745, 1.0),
            diffuse: Vec4::new(0.75164, 0.60648, 0.22648, 1.0),
            specular: Vec4::new(0.628281, 0.555802, 0.366065, 1.0),
            emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
            shininess: 51.2,
        }
    }

    /// Blue plastic inside.
    pub fn back_material() -> Material {
        Material {
            ambient: Vec4::new(0.1, 0.35, 0.7, 1.0),
            diffuse: Vec4::new(0.1, 0.35, 0.7, 1.0),
            specular: Vec4::new(0.5, 0.5, 0.5, 1.0),
            emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
            shininess: 32.0,
        }
    }

    /// Two-sided lighting, light 0, the default scene ambient (0.2, 0.2, 0.2).
    pub fn state() -> LightingState {
        LightingState {
            light_model: LightModel {
                two_side: true,
                ..LightModel::default()
            },
            material: front_material(),
            back_material: Some(back_material()),
            lights: vec![Light {
                position: LIGHT_POSITION,
                ..Light::light0()
            }],
            ..LightingState::default()
        }
    }

    fn kept(offset: Vec3) -> bool {
        offset.dot(CUT_AXIS.normalize()) <= CUT_OFFSET
    }

    pub(super) fn hit(x: f32, y: f32) -> Option<Hit> {
        let front = sphere_offset(CENTER, RADIUS, x, y)?;
        // Through the opening the ray goes on to the far wall, whose outward normal points
        // away from the viewer: there the back face shows.
        let back = Vec3::new(front.x, front.y, -front.z);
        let (offset, back_facing) = if kept(front) {
            (front, false)
        } else if kept(back) {
            (back, true)
        } else {
            return None;
        };
        Some(Hit {
            object: 0,
            position: CENTER + offset,
            normal: offset / RADIUS,
            back_facing,
            texel: None,
        })
    }
}

/// Separate specular (`GL_SEPARATE_SPECULAR_COLOR`): the same textured spheres lit with
/// single color (top row) and separate specular (bottom row).
///
/// The lighting equation gives the same color sum either way: with single color the
/// specular term goes into the primary color, with separate specular into the secondary,
/// and primary + secondary is the same (here nothing is clamped differently, all terms being
/// non-negative). What differs is where the texture comes in. The texture environment
/// (`GL_MODULATE`) multiplies the primary color only; the secondary is added after it. So in
/// the top row the highlight is multiplied by the texture and takes the color of the
/// checks, vanishing on the dark ones, while in the bottom row it stays the light's white on
/// every check. The texture is a check pattern in longitude and latitude, applied by
/// [`compose`], which is not part of the lighting equation.
pub mod separate_specular {
    use super::*;

    /// Sphere center x, as in the material plate.
    pub const COLUMNS_X: [f32; 4] = super::material::COLUMNS_X;
    /// Row centers: single color on top, separate specular below.
    pub const ROWS_Y: [f32; 2] = [2.0, -2.0];
    /// Shininess per column.
    pub const SHININESS: [f32; 4] = [10.0, 25.0, 60.0, 120.0];

    /// The two texel colors of the checks: yellow and dark blue.
    pub const CHECKS: [[u8; 4]; 2] = [[235, 200, 60, 255], [40, 60, 150, 255]];
    /// Checks per radian of longitude and of latitude.
    pub const CHECKS_PER_RADIAN: f32 = 8.0 / core::f32::consts::PI;

    /// The state of the sphere in `row` (0 single color, 1 separate specular), `column`.
    pub fn state(row: usize, column: usize) -> LightingState {
        LightingState {
            light_model: LightModel {
                color_control: if row == 0 {
                    ColorControl::SingleColor
                } else {
                    ColorControl::SeparateSpecularColor
                },
                ..LightModel::default()
            },
            material: Material {
                ambient: Vec4::new(0.3, 0.3, 0.3, 1.0),
                diffuse: Vec4::new(0.8, 0.8, 0.8, 1.0),
                specular: Vec4::new(1.0, 1.0, 1.0, 1.0),
                emission: Vec4::new(0.0, 0.0, 0.0, 1.0),
                shininess: SHININESS[column],
            },
            lights: vec![Light {
                position: material::LIGHT_POSITION,
                ..Light::light0()
            }],
            ..LightingState::default()
        }
    }

    /// The texel at unit normal `n`.
    pub fn texel(n: Vec3) -> [u8; 4] {
        let longitude = n.x.atan2(n.z);
        let latitude = n.y.clamp(-1.0, 1.0).asin();
        let check = |angle: f32| (angle * CHECKS_PER_RADIAN).floor() as i32;
        CHECKS[((check(longitude) + check(latitude)) & 1) as usize]
    }

    fn centers() -> impl Iterator<Item = Vec3> {
        ROWS_Y
            .into_iter()
            .flat_map(|y| COLUMNS_X.map(|x| Vec3::new(x, y, material::CENTER_Z)))
    }

    pub(super) fn objects() -> Vec<(LightingState, bool)> {
        (0..8).map(|k| (state(k / 4, k % 4), true)).collect()
    }

    pub(super) fn hit(x: f32, y: f32) -> Option<Hit> {
        let (object, normal) = unit_sphere_grid(centers(), x, y)?;
        let center = centers().nth(object)?;
        Some(Hit {
            object,
            position: center + normal,
            normal,
            back_facing: false,
            texel: Some(texel(normal)),
        })
    }
}
