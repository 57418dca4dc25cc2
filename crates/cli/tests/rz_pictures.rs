//! The pictures of an axisymmetric (r–z) run: the 3D run's PNG files, the r–z plane drawn
//! with its mirror image about the axis.

mod common;
use common::coldspray;

use std::fs::File;
use std::path::Path;

/// Decodes a PNG file into (width, height, RGB bytes).
fn decode(path: &Path) -> (usize, usize, Vec<u8>) {
    let dec = png::Decoder::new(File::open(path).expect("png file exists"));
    let mut reader = dec.read_info().expect("valid png header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("valid png data");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width as usize, info.height as usize, buf)
}

/// Width of the colour bar at the right of a section picture (px), as the plots draw it.
const BAR_WIDTH: usize = 140;

/// The plotting area `(left, right, top, bottom)` (px, inclusive) of a section picture: in
/// the row through the middle of the image, which crosses the substrate below the crater,
/// the longest run of one colour left of the colour bar; from its left end up and down to
/// the black frame.
fn plotting_area(w: usize, h: usize, rgb: &[u8]) -> (usize, usize, usize, usize) {
    let px = |x: usize, y: usize| -> [u8; 3] {
        let i = 3 * (y * w + x);
        [rgb[i], rgb[i + 1], rgb[i + 2]]
    };
    let y = h / 2;
    let (mut best, mut run) = ((0, 0), (0, 0));
    for x in 1..w - BAR_WIDTH {
        if px(x, y) == px(x - 1, y) && px(x, y) != [255; 3] {
            run.1 = x;
        } else {
            run = (x, x);
        }
        if run.1 - run.0 > best.1 - best.0 {
            best = run;
        }
    }
    let (left, right) = best;
    let black = [0u8; 3];
    let top = (0..y)
        .rev()
        .find(|&t| px(left, t) == black)
        .expect("a frame")
        + 1;
    let bottom = (y..h).find(|&b| px(left, b) == black).expect("a frame") - 1;
    (left, right, top, bottom)
}

/// An r–z run writes the 3D run's pictures under the same names (the crater history, the
/// three sections at the end and at each asked time), and its sections are the r–z plane
/// with its mirror image: left–right symmetric about the axis, the particle's outline
/// (black) as long on both sides. A pixel of the plotting area (below the time stamp) counts
/// as mirrored when its colour is within 2 px of its mirror position (adjacent cells share
/// an edge pixel, which the later one takes); measured: 38 of 242,512 pixels not mirrored
/// in the end volume fraction, 7 in the temperature at 10 ns, all anti-aliased pixels of
/// the outline; 1 in 1000 allowed. About 1 s in debug.
#[test]
fn an_rz_run_draws_the_mirrored_sections_and_the_crater_history() {
    let dir = tempfile::tempdir().unwrap();
    let (ok, out, err) = coldspray(
        &[
            "run",
            "--out",
            "res",
            "--set",
            "mesh.symmetry=axisymmetric",
            "--set",
            "mesh.cells_per_diameter=8",
            "--set",
            "end_time_ns=20",
            "--set",
            "output.interval_ns=5",
            "--set",
            "output.section_times_ns=[10]",
        ],
        dir.path(),
    );
    assert!(ok, "{out}\n{err}");
    let res = dir.path().join("res");
    for f in [
        "crater_depth.png",
        "section_volume_fraction.png",
        "section_plastic_strain.png",
        "section_temperature.png",
        "section_volume_fraction_10ns.png",
        "section_plastic_strain_10ns.png",
        "section_temperature_10ns.png",
    ] {
        assert!(res.join(f).exists(), "{f} missing");
    }
    assert!(!res.join("section_volume_fraction_cooled.png").exists());
    for f in [
        "section_volume_fraction.png",
        "section_temperature_10ns.png",
    ] {
        let (w, h, rgb) = decode(&res.join(f));
        let (left, right, top, bottom) = plotting_area(w, h, &rgb);
        assert!(
            right - left > w / 2 && bottom - top > h / 3,
            "{f}: area {left}..{right} × {top}..{bottom}"
        );
        let px = |x: usize, y: usize| -> [u8; 3] {
            let i = 3 * (y * w + x);
            [rgb[i], rgb[i + 1], rgb[i + 2]]
        };
        // Below the time stamp in the upper-left corner (16 px text, 8 px from the frame).
        let first = top + 40;
        let (mut unmatched, mut black, mut total) = (0, [0usize; 2], 0);
        for y in first..=bottom {
            for x in left..=right {
                let m = left + right - x;
                let c = px(x, y);
                total += 1;
                if !(m.saturating_sub(2).max(left)..=(m + 2).min(right)).any(|mx| px(mx, y) == c) {
                    unmatched += 1;
                }
                if c == [0; 3] && x + 3 < (left + right) / 2 {
                    black[0] += 1;
                } else if c == [0; 3] && x > (left + right) / 2 + 3 {
                    black[1] += 1;
                }
            }
        }
        println!("{f}: {unmatched} of {total} pixels without their mirror, outline {black:?} px");
        assert!(
            unmatched * 1000 < total,
            "{f}: {unmatched} of {total} unmatched"
        );
        // The outline on both sides of the axis, as long on each.
        assert!(
            black[0] > 50 && black[0].abs_diff(black[1]) * 10 < black[0],
            "{black:?}"
        );
    }
}
