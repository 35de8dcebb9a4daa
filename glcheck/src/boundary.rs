//! The campaign's boundary weighting and its edge-case coverage table.
//!
//! Random scenes rarely land exactly where implementations differ, so every campaign scene,
//! after the crate's strategies generate it, gets a few deterministic nudges of its seed
//! ([`weight`]): spot cutoffs of exactly 0, 90 and 180, spot exponents and shininess of 0
//! and 128, zero and huge attenuation coefficients, cones on directional lights, zero and
//! long normals with and without `GL_NORMALIZE`, points exactly at a light or at the eye,
//! colors outside [0, 1] with the clamp off, and two-sided lighting with one face's
//! shininess 0. Each nudge keeps the state valid. [`Coverage`] then counts, from the
//! reference's own terms, how often the campaign reached each of the reference's decided
//! edge cases, so that a pass says what it covered.

use gl_lighting::reference::{self, FACTOR_LIMIT, FLUSH_LIMIT};
use gl_lighting::scene::Scene;
use glam::{Vec3, Vec4Swizzles};
use std::collections::BTreeSet;

/// splitmix64: a tiny deterministic generator, so that a seed's nudges never depend on
/// the crate's strategies or on proptest's generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// True with probability 1/n.
    fn one_in(&mut self, n: u64) -> bool {
        self.next().is_multiple_of(n)
    }

    fn pick<T: Copy>(&mut self, options: &[T]) -> T {
        options[(self.next() % options.len() as u64) as usize]
    }
}

/// Applies seed `seed`'s boundary nudges to `scene` (in place; deterministic).
pub fn weight(scene: &mut Scene, seed: u64) {
    let mut r = Rng(seed ^ 0x5EED_B0DA_u64.rotate_left(17));
    let state = &mut scene.state;
    for l in &mut state.lights {
        if r.one_in(4) {
            l.spot_cutoff = r.pick(&[0.0, 90.0, 180.0]);
        }
        if r.one_in(4) {
            l.spot_exponent = r.pick(&[0.0, 128.0]);
        }
        if l.position.w == 0.0 && r.one_in(3) {
            // A cone on a directional light: its axis along the light's direction (t = 1
            // everywhere, on the edge of a 0 cone) or off it.
            let along = -l.position.xyz();
            l.spot_direction = if along == Vec3::ZERO || r.one_in(2) {
                r.pick(&[Vec3::NEG_Z, Vec3::X, Vec3::new(0.0, -0.6, -0.8)])
            } else {
                along
            };
            l.spot_cutoff = r.pick(&[0.0, 30.0, 90.0]);
        }
        if l.position.w != 0.0 && r.one_in(5) {
            let (k0, k1, k2) = r.pick(&[
                (0.0, 0.0, 1.0),
                (0.0, 1.0, 0.0),
                (1e6, 0.0, 0.0),
                (0.0, 1e6, 0.0),
                (1.0, 0.0, 1e6),
                (0.0, 0.0, 1e-6),
                (0.0, 0.0, 1e30),
            ]);
            l.constant_attenuation = k0;
            l.linear_attenuation = k1;
            l.quadratic_attenuation = k2;
        }
    }
    for m in std::iter::once(&mut state.material).chain(state.back_material.as_mut()) {
        if r.one_in(4) {
            m.shininess = r.pick(&[0.0, 128.0]);
        }
    }
    if r.one_in(5) {
        // Two-sided lighting with one face's shininess 0 and the other's not.
        state.light_model.two_side = true;
        let mut back = *state.back();
        let (front_s, back_s) = r.pick(&[(0.0, 32.0), (32.0, 0.0), (0.0, 128.0)]);
        state.material.shininess = front_s;
        back.shininess = back_s;
        state.back_material = Some(back);
    }
    if r.one_in(5) {
        // Colors outside [0, 1], unclamped: negative terms subtract, sums pass 1.
        state.clamp_vertex_color = false;
        let scale = r.pick(&[-0.5, 2.5, 4.0]);
        let m = &mut state.material;
        m.diffuse = (m.diffuse.xyz() * scale).extend(m.diffuse.w);
        m.specular = (m.specular.xyz() * scale).extend(m.specular.w);
        m.emission = (m.emission.xyz() * -scale.abs() * 0.25).extend(m.emission.w);
    }
    let long_normals = r.one_in(4);
    if long_normals && r.one_in(2) {
        state.normalize = !state.normalize;
    }
    let positional: Vec<Vec3> = state
        .lights
        .iter()
        .filter(|l| l.position.w != 0.0)
        .map(|l| l.position.xyz() / l.position.w)
        .collect();
    let local_viewer = state.light_model.local_viewer;
    for v in &mut scene.vertices {
        if long_normals && r.one_in(4) {
            v.normal = if r.one_in(3) {
                Vec3::ZERO
            } else {
                v.normal.try_normalize().unwrap_or(Vec3::Z) * r.pick(&[8.0, 1000.0])
            };
        }
        if !positional.is_empty() && r.one_in(24) {
            v.position = r.pick(&positional);
        } else if local_viewer && r.one_in(32) {
            v.position = Vec3::ZERO;
        }
    }
}

/// One row of the coverage table: a decided edge case and where the campaign reached it.
#[derive(Clone, Debug, Default)]
struct Row {
    vertices: u64,
    scenes: u64,
}

/// How often the campaign reached each of the reference's decided edge cases, counted on
/// the reference's own terms of each vertex (a vertex counts once per case, whatever the
/// number of lights or faces that reach it).
#[derive(Clone, Debug, Default)]
pub struct Coverage {
    rows: Vec<Row>,
    vertices: u64,
    scenes: u64,
}

/// The edge cases, in the table's order: the README's "Decided edge cases" and the
/// boundaries where implementations differ.
pub const CASES: [&str; 26] = [
    "0^0 spot: exponent 0, t <= 0 inside the cone",
    "0^0 specular: shininess 0, n.h = 0 < n.VP",
    "f_i gate: n.VP = 0 exactly (grazing light)",
    "f_i gate: |n.VP| < 1e-6",
    "cone edge: t = cos(cutoff) exactly",
    "cone edge: |t - cos(cutoff)| < 1e-6",
    "cutoff 0",
    "cutoff 90 (half-space)",
    "cone on a w = 0 light",
    "w != 0, 1: position divided by w",
    "spot exponent 128 inside a cone",
    "shininess 128, n.VP > 0",
    "point at a positional light (VP = 0)",
    "point at the eye, local viewer (VP_e = 0)",
    "zero halfway vector (|h| = 0)",
    "zero normal",
    "non-unit normal, GL_NORMALIZE off",
    "non-unit or zero normal, GL_NORMALIZE on",
    "attenuation saturated at 2^40",
    "attenuation below 2^-63 (may flush)",
    "specular power > 1 (long normal)",
    "specular power saturated at 2^40",
    "att*spot scales a nonzero light ambient",
    "negative term, clamp off",
    "sum outside [0, 1], clamped",
    "two-sided, one face's shininess 0",
];

impl Coverage {
    /// Counts the edge cases `scene` reaches.
    pub fn record(&mut self, scene: &Scene) {
        if self.rows.is_empty() {
            self.rows = vec![Row::default(); CASES.len()];
        }
        let state = &scene.state;
        let mut in_scene = BTreeSet::new();
        for v in &scene.vertices {
            let mut hit = BTreeSet::new();
            let color = v.color.unwrap_or(reference::DEFAULT_COLOR);
            let terms = reference::terms_colored(state, v.position, v.normal, color);
            let faces = std::iter::once((&terms.front, state.material.shininess))
                .chain(terms.back.iter().map(|b| (b, state.back().shininess)));
            for (face, shininess) in faces {
                let mut sum = face.base;
                for (t, l) in face.lights.iter().zip(&state.lights) {
                    sum += t.ambient + t.diffuse + t.specular;
                    let cone = l.spot_cutoff != 180.0;
                    let cos = reference::cos_cutoff(l.spot_cutoff);
                    let inside = cone && t.spot_cone_margin >= 0.0;
                    if inside && l.spot_exponent == 0.0 && t.spot_cone_margin + cos <= 0.0 {
                        hit.insert(0);
                    }
                    if shininess == 0.0 && t.specular_gate == 1.0 && t.n_dot_h == 0.0 {
                        hit.insert(1);
                    }
                    if t.n_dot_vp_signed == 0.0 {
                        hit.insert(2);
                    }
                    if t.n_dot_vp_signed.abs() < 1e-6 {
                        hit.insert(3);
                    }
                    if cone && t.spot_cone_margin == 0.0 {
                        hit.insert(4);
                    }
                    if cone && t.spot_cone_margin.abs() < 1e-6 {
                        hit.insert(5);
                    }
                    if l.spot_cutoff == 0.0 {
                        hit.insert(6);
                    }
                    if l.spot_cutoff == 90.0 {
                        hit.insert(7);
                    }
                    if cone && l.position.w == 0.0 {
                        hit.insert(8);
                    }
                    if l.position.w != 0.0 && l.position.w != 1.0 {
                        hit.insert(9);
                    }
                    if inside && l.spot_exponent == 128.0 && t.spot > 0.0 {
                        hit.insert(10);
                    }
                    if shininess == 128.0 && t.specular_gate == 1.0 {
                        hit.insert(11);
                    }
                    if l.position.w != 0.0
                        && (l.position.xyz() / l.position.w - v.position).length_squared()
                            < f32::MIN_POSITIVE
                    {
                        hit.insert(12);
                    }
                    if t.half_length * t.half_length < f32::MIN_POSITIVE {
                        hit.insert(14);
                    }
                    if t.attenuation >= FACTOR_LIMIT {
                        hit.insert(18);
                    }
                    if t.attenuation < FLUSH_LIMIT {
                        hit.insert(19);
                    }
                    let power = if t.specular_gate == 1.0 {
                        t.n_dot_h.powf(shininess)
                    } else {
                        0.0
                    };
                    if power > 1.0 {
                        hit.insert(20);
                    }
                    if power >= FACTOR_LIMIT {
                        hit.insert(21);
                    }
                    if t.attenuation * t.spot != 1.0 && l.ambient.xyz() != Vec3::ZERO {
                        hit.insert(22);
                    }
                    let negative = |c: Vec3| c.min_element() < 0.0;
                    if !state.clamp_vertex_color
                        && (negative(t.ambient) || negative(t.diffuse) || negative(t.specular))
                    {
                        hit.insert(23);
                    }
                }
                if state.clamp_vertex_color && (sum.min_element() < 0.0 || sum.max_element() > 1.0)
                {
                    hit.insert(24);
                }
            }
            if state.light_model.local_viewer && v.position.length_squared() < f32::MIN_POSITIVE {
                hit.insert(13);
            }
            let n2 = v.normal.length_squared();
            if n2 == 0.0 {
                hit.insert(15);
            }
            if (n2 - 1.0).abs() > 1e-6 {
                hit.insert(if state.normalize { 17 } else { 16 });
            }
            if state.light_model.two_side
                && (state.material.shininess == 0.0) != (state.back().shininess == 0.0)
            {
                hit.insert(25);
            }
            for &i in &hit {
                self.rows[i].vertices += 1;
                in_scene.insert(i);
            }
            self.vertices += 1;
        }
        for i in in_scene {
            self.rows[i].scenes += 1;
        }
        self.scenes += 1;
    }

    /// The table, one line per edge case: the vertices and scenes that reached it.
    pub fn table(&self) -> String {
        let mut s = format!(
            "\nedge-case coverage ({} scenes, {} vertices; counted on the reference's terms):\n",
            self.scenes, self.vertices
        );
        for (i, name) in CASES.iter().enumerate() {
            let row = self.rows.get(i).cloned().unwrap_or_default();
            s += &format!(
                "  {name:<46} {:>7} vertices {:>5} scenes\n",
                row.vertices, row.scenes
            );
        }
        s
    }

    /// The number of vertices that reached case `i` of [`CASES`].
    #[cfg(test)]
    fn vertices_of(&self, i: usize) -> u64 {
        self.rows.get(i).map_or(0, |r| r.vertices)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gl_lighting::scene::SceneVertex;
    use gl_lighting::state::{Light, LightingState};
    use glam::Vec4;

    /// An opaque grey (for readable test states).
    fn grey(v: f32) -> Vec4 {
        Vec4::new(v, v, v, 1.0)
    }

    #[test]
    fn weighting_is_deterministic_and_keeps_states_valid() {
        for seed in 1..200 {
            let mut a = crate::campaign::scene_for(seed, 16).unwrap();
            let b = crate::campaign::scene_for(seed, 16).unwrap();
            assert_eq!(a, b, "seed {seed}");
            assert_eq!(a.state.validate(), Ok(()), "seed {seed}");
            weight(&mut a, seed);
            assert_eq!(a.state.validate(), Ok(()), "seed {seed} weighted twice");
        }
    }

    #[test]
    fn the_counts_are_the_cases_reached() {
        let mut state = LightingState::with_lights([
            Light::point(Vec3::new(0.0, 0.0, -1.0), grey(1.0)).with_ambient(grey(0.5)),
            Light::directional(Vec3::Z, grey(1.0)),
        ]);
        state.lights[0].quadratic_attenuation = 1.0;
        state.light_model.local_viewer = true;
        let scene = Scene {
            state,
            vertices: vec![
                // At the light, and at the eye with a zero normal.
                SceneVertex {
                    position: Vec3::new(0.0, 0.0, -1.0),
                    normal: Vec3::Z,
                    color: None,
                },
                SceneVertex {
                    position: Vec3::ZERO,
                    normal: Vec3::ZERO,
                    color: None,
                },
            ],
        };
        let mut c = Coverage::default();
        c.record(&scene);
        assert_eq!(c.vertices_of(12), 1);
        assert_eq!(c.vertices_of(13), 1);
        assert_eq!(c.vertices_of(15), 1);
        assert_eq!(c.vertices_of(16), 1);
        assert_eq!(c.vertices_of(6), 0);
        // The point at the light has att = 1/(1 + 0) with k2 = 1 at d = 0 ... and the
        // other vertex at d = 1 has att 1/2: both scale the light's ambient.
        assert_eq!(c.vertices_of(22), 1);
        assert!(c.table().contains("point at a positional light (VP = 0)"));
    }
}
