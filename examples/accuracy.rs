//! Measures how far the SIMD kernel is from the scalar reference path.
//!
//! Runs many random states and batches of 8 points (the `gl_lighting::strategies`
//! generators, all features, seeded so every run prints the same numbers for a given
//! build) and compares every term and every final color under `gl_lighting::verify`'s
//! rules. Per term and output it prints:
//!
//! - `max rel`, `max abs`: the worst |kernel - reference|, relative where the magnitude is
//!   at least 0.1 (where the plain rule's 1e-5 relative part applies) and absolute below
//!   (where its 1e-6 floor applies), over the *well-conditioned* values: those whose bound
//!   is at most twice the plain 1e-5 / 1e-6 tolerance;
//! - `amplified`: how many values have a larger bound (a large exponent, a dot product
//!   near cancellation, a short halfway vector), and `used`, the largest fraction of its
//!   bound any of them used (above 1 means outside);
//! - `at step`: values accepted at a step function (the f_i gate, the spot cone, a zero
//!   vector), excluded from the worst cases;
//! - `outside`: values outside the tolerance.
//!
//! It also prints the unit-vector error the dot products imply near cancellation, next to
//! `verify::UNIT_VECTOR_ERROR`, and the instruction set of the build.
//!
//! ```text
//! cargo run --release --features proptest --example accuracy [batches]
//! RUSTFLAGS="-C target-cpu=native" cargo run --release --features proptest \
//!     --target-dir target/native --example accuracy
//! ```

use gl_lighting::strategies::{Config, state_and_points};
use gl_lighting::verify::{self, Point, Quantity, Verdict};
use gl_lighting::{ColorOutput, PointBatch, Shader, reference};
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::TestRunner;

const DEFAULT_BATCHES: usize = 20_000;

/// The terms the README tabulates, in its order.
const TERMS: [Quantity; 7] = [
    Quantity::Attenuation,
    Quantity::Spot,
    Quantity::NDotVp,
    Quantity::NDotH,
    Quantity::Ambient,
    Quantity::Diffuse,
    Quantity::Specular,
];

/// Where the plain rule switches from its absolute floor to relative: 1e-6 / 1e-5 = 0.1.
const ABOVE: f32 = verify::ABSOLUTE_TOLERANCE / verify::RELATIVE_TOLERANCE;

/// The worst cases of one quantity.
///
/// A value is *well conditioned* when its bound is at most twice the plain
/// 1e-5 / 1e-6 tolerance, i.e. the conditioning widening (a large exponent, a dot product
/// near cancellation, a short halfway vector) at most doubles it; the worst errors are
/// measured over those. The others are counted, with the largest fraction of their bound
/// they used.
#[derive(Clone, Copy, Default)]
struct Stats {
    compared: u64,
    /// max |Δ| / max(|kernel|, |reference|) where that is >= 0.1 (the relative part of the
    /// plain rule applies), well-conditioned values only.
    rel: f32,
    /// max |Δ| where the magnitude is below 0.1 (the absolute floor applies).
    abs: f32,
    /// Values that are not well conditioned, and the largest |Δ| / bound among them.
    amplified: u64,
    amplified_used: f32,
    at_step: u64,
    outside: u64,
}

impl Stats {
    fn add(&mut self, reference: f32, other: f32, bound: f32, verdict: Verdict) {
        self.compared += 1;
        match verdict {
            Verdict::AtStep(_) => {
                self.at_step += 1;
                return;
            }
            Verdict::Outside => self.outside += 1,
            Verdict::Within => {}
        }
        let error = (other - reference).abs();
        if bound > 2.0 * verify::tolerance(reference, other) {
            self.amplified += 1;
            if bound.is_finite() {
                self.amplified_used = self.amplified_used.max(error / bound);
            }
            return;
        }
        let magnitude = reference.abs().max(other.abs());
        if magnitude >= ABOVE {
            self.rel = self.rel.max(error / magnitude);
        } else {
            self.abs = self.abs.max(error);
        }
    }

    fn print(&self, name: &str) {
        println!(
            "{name:<21} {:>9.2e} {:>9.2e} {:>10} {:>9} {:>6.3} {:>7} {:>7}",
            self.rel,
            self.abs,
            self.compared,
            self.amplified,
            self.amplified_used,
            self.at_step,
            self.outside
        );
    }
}

fn main() {
    let batches = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(DEFAULT_BATCHES);
    let strategy = state_and_points(&Config::default(), 8);
    let mut runner = TestRunner::deterministic();

    let mut terms = [Stats::default(); TERMS.len()];
    let mut outputs = [Stats::default(); ColorOutput::ALL.len()];
    // The unit-vector error each dot product implies: |Δ| / (|n| · (1 + k/|h|)).
    let (mut implied_vp, mut implied_t, mut implied_h) = (0.0f32, 0.0f32, 0.0f32);

    for _ in 0..batches {
        let (state, points) = strategy
            .new_tree(&mut runner)
            .expect("the strategies never reject")
            .current();
        let shader = Shader::new(&state).expect("generated states are valid");
        let b = PointBatch::from(<[Point; 8]>::try_from(points.as_slice()).expect("8 points"));

        for (point, kernel) in points.iter().zip(shader.terms_batch(&b)) {
            let checks = verify::check_terms(&state, point, &kernel).expect("same shape");
            for c in &checks {
                if let Some(i) = TERMS.iter().position(|&q| q == c.quantity) {
                    terms[i].add(c.reference, c.other, c.bound, c.verdict);
                }
            }
            // Implied errors, from the steps-free reference quantities.
            let r = reference::terms_colored(&state, point.position, point.normal, point.color);
            let n = if state.normalize {
                1.0
            } else {
                point.normal.length()
            };
            let faces = [
                Some((&r.front, &kernel.front)),
                r.back.as_ref().zip(kernel.back.as_ref()),
            ];
            for (rf, kf) in faces.into_iter().flatten() {
                for ((rl, kl), light) in rf.lights.iter().zip(&kf.lights).zip(&state.lights) {
                    // Near cancellation (|x| <= 0.1 |n|), where the error is the direction's.
                    if n > 0.0 && rl.n_dot_vp_signed.abs() <= 0.1 * n {
                        implied_vp =
                            implied_vp.max((kl.n_dot_vp_signed - rl.n_dot_vp_signed).abs() / n);
                    }
                    if n > 0.0 && rl.n_dot_h > 0.0 && rl.n_dot_h <= 0.1 * n && kl.n_dot_h > 0.0 {
                        let k = f32::from(u8::from(!light.is_directional()))
                            + f32::from(u8::from(state.light_model.local_viewer));
                        if rl.half_length > 0.0 {
                            let scale = n * (1.0 + k / rl.half_length);
                            implied_h = implied_h.max((kl.n_dot_h - rl.n_dot_h).abs() / scale);
                        }
                    }
                    let t = rl.spot_cone_margin + reference::cos_cutoff(light.spot_cutoff);
                    if light.is_spot() && !light.is_directional() && t.abs() <= 0.1 {
                        implied_t =
                            implied_t.max((kl.spot_cone_margin - rl.spot_cone_margin).abs());
                    }
                }
            }
        }

        let checks = verify::check_batch(&state, &points, &shader.shade_batch(&b))
            .expect("every stream, 8 colors each");
        for c in checks {
            let i = ColorOutput::ALL
                .iter()
                .position(|&o| o == c.output)
                .expect("listed");
            outputs[i].add(c.reference, c.other, c.bound, c.verdict);
        }
    }

    println!("gl-lighting kernel vs reference: {batches} batches of 8 points (seeded)");
    println!("instruction set: {}\n", gl_lighting::instruction_set());
    println!(
        "{:<21} {:>9} {:>9} {:>10} {:>9} {:>6} {:>7} {:>7}",
        "", "max rel", "max abs", "values", "amplified", "used", "at step", "outside"
    );
    for (q, s) in TERMS.iter().zip(&terms) {
        s.print(q.name());
    }
    for (o, s) in ColorOutput::ALL.iter().zip(&outputs) {
        s.print(&format!("final {}", o.name()));
    }
    println!();
    println!(
        "implied unit-vector error: n.VP {implied_vp:.2e}, t {implied_t:.2e}, n.h {implied_h:.2e} \
         (verify::UNIT_VECTOR_ERROR = {:.2e})",
        verify::UNIT_VECTOR_ERROR
    );
}
