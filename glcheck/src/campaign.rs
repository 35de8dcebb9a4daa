//! The campaign: many random scenes on each Gallium driver, every value outside the verify
//! rules classified, each class of deviation with a minimal scene that reproduces it.
//!
//! The parent (`glcheck campaign`) runs one child per driver (`campaign-driver`), because
//! Mesa picks the driver from `GALLIUM_DRIVER` when the library loads. A child renders the
//! random scenes of consecutive seeds (every fourth with edge-case ranges: exponents and
//! shininess at their limits; each then nudged onto GL's boundaries by
//! [`crate::boundary::weight`]), checks each value with `verify::check_colors`, and names
//! what every value outside the rules has in common with the others of its class
//! ([`classify`]); the values accepted at a step are counted and printed too. For the first occurrence of each class it shrinks the scene: only that
//! vertex, then every light and light-model feature that can go while the same class still
//! fails through Mesa. The reproducer is printed as a scene file, so that
//! `glcheck scene FILE` shows it again.

use crate::Args;
use crate::draw::{self, Renderer};
use gl_lighting::reference::{self, LightTerms, Terms};
use gl_lighting::scene::{Scene, SceneVertex};
use gl_lighting::state::LightingState;
use gl_lighting::strategies::{self, Config};
use gl_lighting::verify::{self, ColorCheck, Verdict};
use gl_lighting::{AosPoints, ColorOutput};
use glam::Vec4;
use std::collections::BTreeMap;
use std::process::Command;
use std::time::Instant;

/// The drivers the campaign runs by default.
pub const DRIVERS: [&str; 2] = ["llvmpipe", "softpipe"];

/// The configuration of seed `seed`: the default strategies, or, for every fourth seed,
/// with the spot exponent and shininess ranges at their limits (both ends are generated
/// exactly), and for another fourth, only lights of the kinds with most steps.
pub fn config_for(seed: u64) -> Config {
    match seed % 4 {
        1 => Config {
            spot_exponent: (127.0, 128.0),
            shininess: (0.0, 1.0),
            ..Config::default()
        },
        2 => Config {
            spot_exponent: (0.0, 1.0),
            shininess: (127.0, 128.0),
            ..Config::default()
        },
        3 => Config {
            directional: false,
            ..Config::default().with_lights(2)
        },
        _ => Config::default(),
    }
}

/// The campaign's scene of `seed`.
pub fn scene_for(seed: u64, vertices: usize) -> Result<Scene, String> {
    let mut scene =
        strategies::random_scene(seed, &config_for(seed), vertices).map_err(|e| e.to_string())?;
    crate::boundary::weight(&mut scene, seed);
    Ok(scene)
}

/// One value outside the rules, with the class it falls in.
#[derive(Clone, Debug)]
pub struct Deviation {
    /// The class ([`classify`]).
    pub class: &'static str,
    /// The check.
    pub check: ColorCheck,
}

/// The color streams an implementation produced for a scene, each with its output.
pub type Outputs = Vec<(ColorOutput, Vec<Vec4>)>;

/// What the campaign judges: an implementation that lights a scene's vertices.
pub trait Subject {
    /// The streams it produced for `scene`, and the number of values its own method check
    /// compared (an error if that check failed).
    fn outputs(&mut self, scene: &Scene) -> Result<(Outputs, usize), String>;
    /// The class of a value outside the rules.
    fn classify(
        &self,
        state: &LightingState,
        v: &SceneVertex,
        c: &ColorCheck,
        terms: &Terms,
    ) -> &'static str;
    /// Called between scenes, every `n`th: may start a fresh context.
    fn refresh(&mut self) -> Result<(), String> {
        Ok(())
    }
    /// `GL_RENDERER` and friends.
    fn describe(&self) -> String;
}

/// Mesa's fixed-function lighting, through [`Renderer`].
pub struct FixedFunction(pub Renderer);

impl Subject for FixedFunction {
    fn outputs(&mut self, scene: &Scene) -> Result<(Outputs, usize), String> {
        let rendered = self.0.render(scene, true)?;
        if let Some(m) = rendered.method_mismatches.first() {
            return Err(format!("the method's own check failed: {m}"));
        }
        Ok((draw::streams(&rendered.output), rendered.method_values))
    }

    fn classify(
        &self,
        state: &LightingState,
        v: &SceneVertex,
        c: &ColorCheck,
        terms: &Terms,
    ) -> &'static str {
        classify(state, v, c, terms)
    }

    fn refresh(&mut self) -> Result<(), String> {
        // A context keeps every program it compiled (about 1 MB a scene on llvmpipe, and
        // slower as it grows): start a fresh one now and then.
        self.0 = Renderer::new()?;
        Ok(())
    }

    fn describe(&self) -> String {
        self.0.describe()
    }
}

/// What one scene's check found.
pub struct Checked {
    /// The values outside the verify rules, classified.
    pub found: Vec<Deviation>,
    /// The number of values compared.
    pub values: usize,
    /// The number of values the subject's own method check compared.
    pub method_values: usize,
    /// The values accepted at a step (outside the tolerance, on the other side of a step
    /// the reference is within `STEP_EPSILON` of), by step: printed, because a pass that
    /// leans on them says less than one that does not.
    pub at_steps: BTreeMap<String, usize>,
}

/// Lights `scene` with `subject` and checks every value with the verify rules.
pub fn deviations(subject: &mut dyn Subject, scene: &Scene) -> Result<Checked, String> {
    let (streams, method_values) = subject.outputs(scene)?;
    let outputs: Vec<(ColorOutput, &[Vec4])> =
        streams.iter().map(|(o, v)| (*o, v.as_slice())).collect();
    let position: Vec<_> = scene.vertices.iter().map(|v| v.position).collect();
    let normal: Vec<_> = scene.vertices.iter().map(|v| v.normal).collect();
    let color: Vec<_> = scene
        .vertices
        .iter()
        .map(|v| v.color.unwrap_or(reference::DEFAULT_COLOR))
        .collect();
    let points = AosPoints {
        position: &position,
        normal: &normal,
        color: Some(&color),
    };
    let checks =
        verify::check_colors(&scene.state, &points, &outputs).map_err(|e| e.to_string())?;
    let n = checks.len();
    let mut at_steps = BTreeMap::new();
    for c in &checks {
        if let Verdict::AtStep(step) = c.verdict {
            *at_steps.entry(step.to_string()).or_insert(0) += 1;
        }
    }
    let found = checks
        .into_iter()
        .filter(|c| c.verdict == Verdict::Outside)
        .map(|c| {
            let v = &scene.vertices[c.vertex];
            let terms = reference::terms_colored(
                &scene.state,
                v.position,
                v.normal,
                v.color.unwrap_or(reference::DEFAULT_COLOR),
            );
            Deviation {
                class: subject.classify(&scene.state, v, &c, &terms),
                check: c,
            }
        })
        .collect();
    Ok(Checked {
        found,
        values: n,
        method_values,
        at_steps,
    })
}

fn is_back(o: ColorOutput) -> bool {
    matches!(
        o,
        ColorOutput::BackColor | ColorOutput::BackPrimary | ColorOutput::BackSecondary
    )
}

/// Names the class of a value outside the rules from the reference's own terms at that
/// vertex. The classes are the deviations the campaign found; anything else is
/// `unclassified`, printed in full.
pub fn classify(
    state: &LightingState,
    v: &SceneVertex,
    c: &ColorCheck,
    terms: &Terms,
) -> &'static str {
    let face = if is_back(c.output) {
        terms.back.as_ref().unwrap_or(&terms.front)
    } else {
        &terms.front
    };
    let secondary = matches!(
        c.output,
        ColorOutput::Secondary | ColorOutput::BackSecondary
    );
    let at_light = state.lights.iter().any(|l| {
        l.position.w != 0.0
            && (l.position.truncate() / l.position.w - v.position).length_squared()
                < f32::MIN_POSITIVE
    });
    if at_light {
        return "point-at-light";
    }
    if state.light_model.local_viewer && v.position.length_squared() < f32::MIN_POSITIVE {
        return "point-at-eye";
    }
    if secondary && c.channel == 3 {
        return "secondary-alpha";
    }
    let back = is_back(c.output);
    if back
        && state.color_material.is_some_and(|cm| {
            cm.face == gl_lighting::state::Face::Back
                && cm.mode != gl_lighting::state::ColorMaterialMode::Emission
        })
    {
        return "back-color-material";
    }
    let shininess = |b: bool| {
        if b {
            state.back().shininess
        } else {
            state.material.shininess
        }
    };
    // A long normal raised to a high shininess: the reference saturates the power at
    // FACTOR_LIMIT (a decided edge case), Mesa computes it in f32 up to infinity, then
    // inf * 0 (a closed gate, a spot factor or a product of 0) or inf - inf, for any light
    // of the face. Where h is within rounding of zero, n.h may be anything up to |n|.
    let n_len = v.normal.length();
    if face.lights.iter().any(|t| {
        let n_dot_h = if direction_is_noise(t) {
            n_len
        } else {
            t.n_dot_h
        };
        n_dot_h.powf(shininess(back)) >= reference::FACTOR_LIMIT
    }) {
        return "specular-power-saturation";
    }
    // Mesa drops the specular exponent when no active face has one (both zero, or the
    // front's zero with one-sided lighting): then LIT gets n.VP as its exponent.
    let all_zero =
        shininess(false) == 0.0 && (!state.light_model.two_side || shininess(true) == 0.0);
    let face_lights = face.lights.iter().zip(&state.lights);
    let specular_differs = |l: &LightTerms| l.specular != glam::Vec3::ZERO;
    if all_zero
        && face_lights.clone().any(|(t, l)| {
            let attenuated = l.position.w != 0.0
                && (l.constant_attenuation != 1.0
                    || l.linear_attenuation != 0.0
                    || l.quadratic_attenuation != 0.0);
            // (n.VP)^(n.VP) overflows for a long normal: then even a zero term (a spot
            // factor or a product of 0) is inf * 0 = NaN.
            (attenuated || l.spot_cutoff != 180.0)
                && t.specular_gate == 1.0
                && (specular_differs(t) || t.n_dot_vp.powf(t.n_dot_vp) >= f32::MAX)
        })
    {
        return "shininess-0-exponent-n.VP";
    }
    // llvmpipe's 0^0 = 0 where n.h = 0, or where h is within rounding of zero and Mesa's
    // n.h, whatever its rounding made it, is <= 0.
    if shininess(back) == 0.0
        && face_lights.clone().any(|(t, _)| {
            t.specular_gate == 1.0
                && (t.n_dot_h == 0.0 || direction_is_noise(t))
                && specular_differs(t)
        })
    {
        return "zero-to-the-zero-specular";
    }
    "unclassified"
}

/// Whether the halfway vector of a light is within rounding of zero (VP and VP_e opposite to
/// within a few ulps): its direction, and so n.h, is then rounding noise in any f32
/// implementation. The verify rules accept any n.h in [0, |n|] there (their error for ĥ,
/// UNIT_VECTOR_ERROR * (1 + 2 / |h|), reaches 1); the classes must too, or a deviation of a
/// known class at such a vertex (the reference's n.h is one draw of the noise, Mesa's
/// another) is left unclassified.
fn direction_is_noise(t: &LightTerms) -> bool {
    verify::UNIT_VECTOR_ERROR * (1.0 + 2.0 / t.half_length) >= 1.0
}

/// What a reproducer shows for one vertex: the class's checks and the reference's terms.
fn describe(scene: &Scene, vertex: usize, found: &[Deviation]) -> String {
    let mut s = String::new();
    let v = &scene.vertices[vertex];
    s += &format!(
        "    vertex {vertex}: position {:?} normal {:?} color {:?}\n",
        v.position.to_array(),
        v.normal.to_array(),
        v.color.map(|c| c.to_array())
    );
    for d in found.iter().filter(|d| d.check.vertex == vertex) {
        s += &format!("    {}\n", d.check);
    }
    let terms = reference::terms_colored(
        &scene.state,
        v.position,
        v.normal,
        v.color.unwrap_or(reference::DEFAULT_COLOR),
    );
    let faces =
        std::iter::once(("front", &terms.front)).chain(terms.back.iter().map(|b| ("back", b)));
    for (name, f) in faces {
        for (i, l) in f.lights.iter().enumerate() {
            s += &format!("    {name} light {i}: {}\n", light_terms(l));
        }
    }
    s
}

fn light_terms(l: &LightTerms) -> String {
    format!(
        "att {:e} spot {:e} (cone margin {:e}) n.VP {:e} f {} n.h {:e} |h| {:e} spec {:?}",
        l.attenuation,
        l.spot,
        l.spot_cone_margin,
        l.n_dot_vp_signed,
        l.specular_gate,
        l.n_dot_h,
        l.half_length,
        l.specular.to_array()
    )
}

/// Shrinks `scene` to one vertex and the fewest lights and features with which Mesa still
/// shows `class`.
pub fn minimize(subject: &mut dyn Subject, scene: &Scene, vertex: usize, class: &str) -> Scene {
    let mut shows = |s: &Scene| {
        deviations(subject, s)
            .map(|c| c.found.iter().any(|d| d.class == class))
            .unwrap_or(false)
    };
    let mut best = Scene {
        state: scene.state.clone(),
        vertices: vec![scene.vertices[vertex]],
    };
    if !shows(&best) {
        // Not reproducible alone: keep the whole scene.
        return scene.clone();
    }
    let mut i = 0;
    while i < best.state.lights.len() {
        let mut s = best.clone();
        s.state.lights.remove(i);
        if shows(&s) {
            best = s;
        } else {
            i += 1;
        }
    }
    let simplifications: [fn(&mut Scene); 5] = [
        |s| s.state.light_model.two_side = false,
        |s| s.state.light_model.local_viewer = false,
        |s| {
            s.state.light_model.color_control = gl_lighting::state::ColorControl::SingleColor;
        },
        |s| s.state.normalize = false,
        |s| s.state.clamp_vertex_color = true,
    ];
    for simplify in simplifications {
        let mut s = best.clone();
        simplify(&mut s);
        if s.state.validate().is_ok() && shows(&s) {
            best = s;
        }
    }
    // Then round values, each kept where the class still shows: OpenGL's defaults, else
    // plain ones.
    let grey = |v: f32| Vec4::new(v, v, v, 1.0);
    let colors = [grey(0.0), grey(0.2), grey(0.5), grey(0.8), grey(1.0)];
    type Field = fn(&mut Scene) -> Option<&mut Vec4>;
    let mut fields: Vec<Field> = vec![
        |s| Some(&mut s.state.light_model.ambient),
        |s| Some(&mut s.state.material.ambient),
        |s| Some(&mut s.state.material.diffuse),
        |s| Some(&mut s.state.material.specular),
        |s| Some(&mut s.state.material.emission),
        |s| s.state.back_material.as_mut().map(|m| &mut m.ambient),
        |s| s.state.back_material.as_mut().map(|m| &mut m.diffuse),
        |s| s.state.back_material.as_mut().map(|m| &mut m.specular),
        |s| s.state.back_material.as_mut().map(|m| &mut m.emission),
        |s| s.vertices[0].color.as_mut(),
    ];
    let light_fields: [Field; 6] = [
        |s| s.state.lights.get_mut(0).map(|l| &mut l.ambient),
        |s| s.state.lights.get_mut(0).map(|l| &mut l.diffuse),
        |s| s.state.lights.get_mut(0).map(|l| &mut l.specular),
        |s| s.state.lights.get_mut(1).map(|l| &mut l.ambient),
        |s| s.state.lights.get_mut(1).map(|l| &mut l.diffuse),
        |s| s.state.lights.get_mut(1).map(|l| &mut l.specular),
    ];
    fields.extend(light_fields);
    for field in fields {
        for c in colors {
            let mut s = best.clone();
            match field(&mut s) {
                Some(v) if *v != c => *v = c,
                _ => break,
            }
            if shows(&s) {
                best = s;
                break;
            }
        }
    }
    best
}

struct Class {
    values: usize,
    scenes: usize,
    worst: f32,
    worst_at: String,
    first_seed: u64,
    reproducer: String,
    details: String,
}

/// `campaign-driver`: the campaign on the driver this process loaded.
pub fn driver_main(args: &Args) -> Result<bool, String> {
    args.check_known(&["seed", "scenes", "vertices", "dump"])?;
    let first: u64 = args.number("seed", 1)?;
    let count: u64 = args.number("scenes", 1000)?;
    let vertices: usize = args.number("vertices", 64)?;
    let mut subject = FixedFunction(Renderer::new()?);
    run(
        &mut subject,
        first,
        count,
        vertices,
        args.get("dump").is_some(),
        &|c| c != "unclassified",
    )
}

/// The campaign on `subject`: seeds `first..first + count`, `vertices` each; prints every
/// class with a minimal scene, the edge-case coverage, and returns whether every class
/// seen is `accepted`.
pub fn run(
    subject: &mut dyn Subject,
    first: u64,
    count: u64,
    vertices: usize,
    dump: bool,
    accepted: &dyn Fn(&str) -> bool,
) -> Result<bool, String> {
    if count == 0 {
        return Err("--scenes: 0 scenes would check nothing".into());
    }
    println!("driver: {}", subject.describe());
    let mut coverage = crate::boundary::Coverage::default();
    let start = Instant::now();
    let mut classes: BTreeMap<&'static str, Class> = BTreeMap::new();
    let mut at_steps: BTreeMap<String, usize> = BTreeMap::new();
    let (mut values, mut failing_scenes, mut method_values) = (0usize, 0usize, 0usize);
    for seed in first..first + count {
        if seed != first && (seed - first).is_multiple_of(100) {
            subject.refresh()?;
        }
        let scene = scene_for(seed, vertices)?;
        coverage.record(&scene);
        let Checked {
            found,
            values: n,
            method_values: m,
            at_steps: steps,
        } = deviations(subject, &scene).map_err(|e| format!("seed {seed}: {e}"))?;
        values += n;
        method_values += m;
        for (step, k) in steps {
            *at_steps.entry(step).or_insert(0) += k;
        }
        if !found.is_empty() {
            failing_scenes += 1;
        }
        let mut seen_here: Vec<&str> = Vec::new();
        if dump {
            let mut vs: Vec<usize> = found
                .iter()
                .filter(|d| d.class == "unclassified")
                .map(|d| d.check.vertex)
                .collect();
            vs.dedup();
            for v in vs {
                println!(
                    "seed {seed} (two_side {}, local {}, sep {}, normalize {}, clamp {}):\n{}",
                    scene.state.light_model.two_side,
                    scene.state.light_model.local_viewer,
                    scene.state.light_model.separate_specular(),
                    scene.state.normalize,
                    scene.state.clamp_vertex_color,
                    describe(&scene, v, &found)
                );
            }
        }
        for d in &found {
            let new = !classes.contains_key(d.class);
            let entry = classes.entry(d.class).or_insert_with(|| Class {
                values: 0,
                scenes: 0,
                worst: 0.0,
                worst_at: String::new(),
                first_seed: seed,
                reproducer: String::new(),
                details: String::new(),
            });
            entry.values += 1;
            if !seen_here.contains(&d.class) {
                seen_here.push(d.class);
                entry.scenes += 1;
            }
            let e = d.check.error();
            if e > entry.worst || e.is_nan() && !entry.worst.is_nan() {
                entry.worst = e;
                entry.worst_at = format!("seed {seed}: {}", d.check);
            }
            if new {
                let min = minimize(subject, &scene, d.check.vertex, d.class);
                let min_found = deviations(subject, &min)?.found;
                let v = min_found
                    .iter()
                    .find(|x| x.class == d.class)
                    .map_or(0, |x| x.check.vertex);
                entry.details = describe(&min, v, &min_found);
                entry.reproducer = min.to_json();
            }
        }
    }
    let elapsed = start.elapsed().as_secs_f64();
    let names: Vec<&str> = classes.keys().copied().collect();
    // One line for scripts and the CI test: the classes seen, sorted.
    println!("classes: {}", names.join(","));
    println!(
        "{count} scenes (seeds {first}..{}), {vertices} vertices each, {values} values compared, {} scenes with deviations, {elapsed:.1} s",
        first + count - 1,
        failing_scenes
    );
    if method_values > 0 {
        println!(
            "method check: {method_values} values read two ways agree (front: points and flat \
             triangles; back: clockwise triangles and glFrontFace(GL_CW); fixed-function sum \
             and shader primary + secondary)"
        );
    }
    // The values a step accepted: outside the tolerance but on the other side of a step
    // function the reference is within STEP_EPSILON of (an exclusive cone edge shows here).
    let steps: Vec<String> = at_steps
        .iter()
        .map(|(step, k)| format!("{k} at {step}"))
        .collect();
    println!(
        "accepted at a step: {}",
        if steps.is_empty() {
            "none".to_string()
        } else {
            steps.join(", ")
        }
    );
    if classes.is_empty() {
        println!("no deviations: every value within the verify rules");
    }
    for (name, c) in &classes {
        println!(
            "\n[{name}] {} values in {} scenes; worst |error| {:e} ({}); first seed {}",
            c.values, c.scenes, c.worst, c.worst_at, c.first_seed
        );
        println!("  minimal scene:");
        for line in c.reproducer.lines() {
            println!("    {line}");
        }
        print!("{}", c.details);
    }
    print!("{}", coverage.table());
    // A value outside the rules that no documented class explains is a failure.
    Ok(classes.keys().all(|c| accepted(c)))
}

/// `campaign`: [`driver_main`] on each driver in a child process, then the summary.
pub fn main(args: &Args) -> Result<bool, String> {
    args.check_known(&["seed", "scenes", "vertices", "drivers"])?;
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let drivers: Vec<String> = args
        .get("drivers")
        .map_or(DRIVERS.join(","), str::to_string)
        .split(',')
        .map(str::to_string)
        .collect();
    let mut child_args = vec!["campaign-driver".to_string()];
    for k in ["seed", "scenes", "vertices"] {
        if let Some(v) = args.get(k) {
            child_args.push(format!("--{k}"));
            child_args.push(v.to_string());
        }
    }
    let mut ok = true;
    for d in &drivers {
        println!("=== {d}");
        let status = Command::new(&exe)
            .args(&child_args)
            .env("GALLIUM_DRIVER", d)
            .status()
            .map_err(|e| format!("{}: {e}", exe.display()))?;
        if !status.success() {
            println!("{d}: the campaign failed ({status})");
            ok = false;
        }
    }
    Ok(ok)
}
