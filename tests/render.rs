//! The `render` example's plates: both paths agree pixel for pixel, and chosen pixels have
//! the colors the lighting equation gives by hand.

#[path = "../examples/render/plates.rs"]
mod plates;

use plates::{BACKGROUND, Path, Plate, pixel_center, render};

/// Small enough to render every plate twice quickly; 120 x 90 keeps pixel size 0.1, so
/// pixel centers sit at x = -5.95 + 0.1 i and y = 4.45 - 0.1 j.
const W: u32 = 120;
const H: u32 = 90;

#[test]
fn both_paths_agree_on_every_plate() {
    for plate in Plate::ALL {
        let simd = render(plate, W, H, Path::Simd).unwrap();
        let reference = render(plate, W, H, Path::Reference).unwrap();
        let n = simd.pixels.len();
        assert_eq!(n, (W * H) as usize);

        // The comparison means something only if the plate is mostly lit and varied.
        let lit = plates::cast(plate, W, H).lit_pixels();
        assert!(
            lit > n / 5,
            "{}: only {lit} of {n} pixels lit",
            plate.name()
        );
        let mut distinct = simd.pixels.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert!(
            distinct.len() > 200,
            "{}: {} colors",
            plate.name(),
            distinct.len()
        );

        let mut differing = 0;
        for (k, (a, b)) in simd.pixels.iter().zip(&reference.pixels).enumerate() {
            if a != b {
                differing += 1;
                let d = (0..4).map(|c| a[c].abs_diff(b[c])).max().unwrap();
                assert!(
                    d <= 1,
                    "{}: pixel ({}, {}) is {a:?} on the SIMD path, {b:?} on the reference",
                    plate.name(),
                    k % W as usize,
                    k / W as usize
                );
            }
        }
        // At least 99.9% identical: at most 10 of the 10 800 pixels differ.
        assert!(
            differing * 1000 <= n,
            "{}: {differing} of {n} pixels differ",
            plate.name()
        );
    }
}

/// Asserts that pixel (i, j) of `plate` is `expected` on both paths.
fn assert_pixel(plate: Plate, i: u32, j: u32, expected: [u8; 4]) {
    for path in Path::ALL {
        let image = render(plate, W, H, path).unwrap();
        assert_eq!(
            image.pixel(i, j),
            expected,
            "{} ({i}, {j}) on the {} path",
            plate.name(),
            path.name()
        );
    }
}

fn assert_center(i: u32, j: u32, x: f32, y: f32) {
    let (cx, cy) = pixel_center(i, j, W, H);
    assert!(
        (cx - x).abs() < 1e-5 && (cy - y).abs() < 1e-5,
        "pixel ({i}, {j}) is at ({cx}, {cy})"
    );
}

/// The material plate, at the pixel of each sphere nearest the point whose normal is the
/// light direction L = (0, 3, 2) / sqrt(13) = (0, 0.832050, 0.554700), i.e. the point
/// (cx, cy + 0.832). That pixel is at (cx, cy + 0.85): offset and normal
/// n = (0, 0.85, sqrt(1 - 0.7225)) = (0, 0.85, 0.526783).
///   n.L = (0.85 * 3 + 0.526783 * 2) / 3.605551 = 3.603565 / 3.605551 = 0.999449
/// With the infinite viewer, h = normalize(L + (0, 0, 1)) = (0, 0.832050, 1.554700) / 1.763349
///   = (0, 0.471858, 0.881675), and n.h = 0.85 * 0.471858 + 0.526783 * 0.881675 = 0.865530,
///   n.h^5 = 0.485748, n.h^100 = 5.3e-7.
/// The light's ambient is 0, so c = e + a * 0.4 + (0.1, 0.5, 0.8) n.L + s n.h^shininess, and
/// 8 bits are floor(255 c + 0.5) after clamping.
#[test]
fn material_plate_pixels() {
    let columns = [22, 47, 72, 97]; // x = -3.75, -1.25, 1.25, 3.75
    let rows = [6, 36, 66]; // y = 3.85, 0.85, -2.15
    for (k, &i) in columns.iter().enumerate() {
        for (r, &j) in rows.iter().enumerate() {
            let (x, y) = (plates::material::COLUMNS_X[k], plates::material::ROWS_Y[r]);
            assert_center(i, j, x, y + 0.85);
        }
    }
    let m = Plate::Material;
    // Row 0, column 0 (no ambient, diffuse only): (0.1, 0.5, 0.8) * 0.999449
    //   = (0.099945, 0.499725, 0.799559) -> 25.49, 127.43, 203.89 (+0.5, floor).
    assert_pixel(m, 22, 6, [25, 127, 204, 255]);
    // Row 1 (ambient 0.7), column 0: 0.7 * 0.4 = 0.28 added:
    //   (0.379945, 0.779725, 1.079559 -> 1) -> 96.89, 198.83, 255.
    assert_pixel(m, 22, 36, [97, 199, 255, 255]);
    // Row 0, column 1 (specular 1, shininess 5): + 0.485748:
    //   (0.585693, 0.985473, 1.285 -> 1) -> 149.35, 251.30, 255.
    assert_pixel(m, 47, 6, [149, 251, 255, 255]);
    // Row 2 (ambient (0.8, 0.8, 0.2)), column 2 (shininess 100, specular ~5e-7):
    //   (0.32, 0.32, 0.08) + (0.099945, 0.499725, 0.799559)
    //   = (0.419945, 0.819725, 0.879559) -> 107.09, 209.03, 224.29.
    assert_pixel(m, 72, 66, [107, 209, 224, 255]);
    // Row 1, column 3 (emission (0.3, 0.2, 0.2, 0); alpha stays the diffuse alpha 1):
    //   (0.3, 0.2, 0.2) + 0.28 + (0.099945, 0.499725, 0.799559)
    //   = (0.679945, 0.979725, 1.08 -> 1) -> 173.39, 249.83, 255.
    assert_pixel(m, 97, 36, [173, 250, 255, 255]);
    // A corner: no sphere, black.
    assert_pixel(m, 0, 0, BACKGROUND);
}

/// The spot plate at P = (5.05, -2.05, -5), pixel (110, 65): a flat tile (n = (0, 0, 1))
/// outside the spot cone, lit by the two positional lights only.
///   Spot: from S = (-3, 2, 1) along s = (1, -1.5, -6); P - S = (8.05, -4.05, -6),
///     cos = (8.05 + 6.075 + 36) / (10.826 * 6.265) = 0.739, 42.4 degrees > the 20 degree
///     cutoff: spot factor 0, so nothing of that light, not even its ambient.
///   Red at P + (-4, 0, 3): d = 5, att = 1 / (0.5 + 0.125 * 25) = 8/29 = 0.275862,
///     n.VP = 3/5, h ~ (-0.8, 0, 0.6) + (0, 0, 1), n.h = 1.6 / sqrt(3.2) = 0.894427,
///     n.h^20 = 0.8^10 = 0.107374;
///     term = 0.275862 * (0.8 * 0.6 + 0.6 * 0.107374) * (1, 0.25, 0.15)
///          = 0.150186 * (1, 0.25, 0.15) = (0.150186, 0.037547, 0.022528).
///   Blue at P + (-2, -1, 2): d = 3, att = 1 / (0.4 + 0.2 * 3) = 1, n.VP = 2/3,
///     h ~ (-2, -1, 5), n.h = 5 / sqrt(30), n.h^20 = (5/6)^10 = 0.161506;
///     term = (0.8 * 2/3 + 0.6 * 0.161506) * (0.2, 0.4, 1) = 0.630237 * (0.2, 0.4, 1)
///          = (0.126047, 0.252095, 0.630237).
///   Scene ambient 0.1 * material ambient 0.2 = 0.02.
///   c = (0.296233, 0.309642, 0.672765) -> 75.54, 78.96, 171.56 (+0.5, floor).
#[test]
fn spot_plate_pixel_outside_the_cone() {
    assert_center(110, 65, 5.05, -2.05);
    assert_eq!(plates::spot::tile(5.05, -2.05), Some((22, 13)));
    assert_eq!(plates::spot::slope(22, 13), (0.0, 0.0));
    assert_pixel(Plate::Spot, 110, 65, [76, 79, 172, 255]);
}

/// The two-sided plate at pixel (70, 50), (x, y) = (1.05, -0.55): offset (2, -1) from the
/// sphere center (-0.95, 0.45), radius 3, so the front hit is at offset (2, -1, 2) and the back
/// at (2, -1, -2). The front one is cut away: its distance along the cut axis
/// (0.6, -0.5, 1) / 1.268858 is (1.2 + 0.5 + 2) / 1.268858 = 2.916 > 1.8. The ray goes on to
/// the far wall, whose outward normal n = (2, -1, -2) / 3 faces away from the viewer: the back
/// face shows, lit with the back material and -n = (-2, 1, 2) / 3.
///   L = (-1, 1, 2) / sqrt(6): -n.L = (2 + 1 + 4) / (3 sqrt 6) = 0.952579.
///   h = normalize(L + (0, 0, 1)) = (-0.408248, 0.408248, 1.816497) / 1.906041
///     = (-0.214186, 0.214186, 0.953011); -n.h = (0.428372 + 0.214186 + 1.906022) / 3
///     = 0.849534, ^32 = 0.005417, times specular 0.5 = 0.002709.
///   c = a * 0.2 + a * 0.952579 + 0.002709 with a = d = (0.1, 0.35, 0.7)
///     = (0.117967, 0.406111, 0.809514) -> 30.08, 103.56, 206.43 (+0.5, floor).
/// (The front material there would be gold; +n would give ambient only.)
#[test]
fn two_sided_plate_back_face_pixel() {
    assert_center(70, 50, 1.05, -0.55);
    assert_pixel(Plate::TwoSided, 70, 50, [30, 104, 206, 255]);
}

/// The separate-specular plate, column 0 (shininess 10), at offset (-0.1, 0.05) from the
/// sphere center: pixel (21, 24) in the single-color row (center y = 2) and (21, 64) in the
/// separate-specular row (y = -2). Normal n = (-0.1, 0.05, sqrt(0.9875)) = (-0.1, 0.05,
/// 0.993730); the light is the material plate's, L = (0, 0.832050, 0.554700).
///   n.L = (0.15 + 1.987461) / 3.605551 = 0.592826;
///   n.h = 0.05 * 0.471858 + 0.993730 * 0.881675 = 0.899740, ^10 = 0.347671.
///   primary without specular = 0.3 * 0.2 + 0.8 * 0.592826 = 0.534261 -> 136.74 -> 136;
///   specular = 0.347671 -> 89.16 -> 89; their sum 0.881932 -> 225.39 -> 225.
/// Texel: longitude atan2(-0.1, 0.993730) = -0.1003 rad, latitude asin(0.05) = 0.0500 rad;
/// at 8/pi checks per radian they fall in checks -1 and 0, odd: the dark blue (40, 60, 150).
/// GL_MODULATE is round(t c / 255) = (t c + 127) / 255:
///   single color: the whole sum is modulated: (40, 60, 150) * 225 / 255 -> (35, 53, 132);
///   separate: the primary is modulated, (40, 60, 150) * 136 / 255 -> (21, 32, 80), then the
///   specular is added: (110, 121, 169).
#[test]
fn separate_specular_adds_the_highlight_after_the_texture() {
    assert_center(21, 24, -3.85, 2.05);
    assert_center(21, 64, -3.85, -1.95);
    assert_pixel(Plate::SeparateSpecular, 21, 24, [35, 53, 132, 255]);
    assert_pixel(Plate::SeparateSpecular, 21, 64, [110, 121, 169, 255]);
}

/// The command line's names, and the default view: 600 x 450 pixels of side 0.02, the first
/// centered at (-6 + 0.01, 4.5 - 0.01).
#[test]
fn names_and_default_view() {
    for plate in Plate::ALL {
        assert_eq!(Plate::from_name(plate.name()), Some(plate));
    }
    for path in Path::ALL {
        assert_eq!(Path::from_name(path.name()), Some(path));
    }
    assert_eq!(Plate::from_name("Material"), None);
    let (w, h) = plates::DEFAULT_SIZE;
    let (x, y) = pixel_center(0, 0, w, h);
    assert!(
        (x + 5.99).abs() < 1e-6 && (y - 4.49).abs() < 1e-6,
        "({x}, {y})"
    );
    let (x, y) = pixel_center(w - 1, h - 1, w, h);
    assert!(
        (x - 5.99).abs() < 1e-6 && (y + 4.49).abs() < 1e-6,
        "({x}, {y})"
    );
}
