//! Text extents without a font file.
//!
//! The SVG figures leave text layout to the browser (`font-family: sans-serif`), so the
//! space a label takes is not known exactly when a figure is drawn. [`text_width`]
//! estimates it from advance widths: for each character the larger of those of
//! Liberation Sans (the metrics of Arial and Helvetica, which browsers use for
//! `sans-serif` on Windows, macOS and most Linux systems) and of DejaVu Sans (the widest
//! common fallback), measured in headless Chromium. Kerning, which only narrows text, is
//! ignored. So a box sized with [`text_width`] holds its text in any of those fonts, and
//! `scripts/check-report.sh` checks in the rendered page that it does.
//!
//! Combining marks (the dot of `u̇`) count 0.08 em, as a fallback font may give them a
//! width; a character outside the tables counts a full em.

/// Advance widths of the ASCII characters 32..=126, regular (thousandths of an em).
#[rustfmt::skip]
const ASCII: [u16; 95] = [
    318, 401, 460, 838, 636, 950, 780, 275, 390, 390, 500, 838, 318, 361, 318, 337,
    636, 636, 636, 636, 636, 636, 636, 636, 636, 636, 337, 337, 838, 838, 838, 556,
    1015, 684, 686, 722, 770, 667, 611, 778, 752, 295, 500, 667, 557, 863, 748, 787,
    667, 787, 722, 667, 611, 732, 684, 989, 685, 667, 685, 390, 337, 390, 838, 556,
    500, 613, 635, 550, 635, 615, 352, 635, 634, 278, 278, 579, 278, 974, 634, 612,
    635, 635, 411, 521, 392, 634, 592, 818, 592, 592, 525, 636, 337, 636, 838,
];

/// The same, bold.
#[rustfmt::skip]
const ASCII_BOLD: [u16; 95] = [
    348, 456, 521, 838, 696, 1002, 872, 306, 457, 457, 523, 838, 380, 415, 380, 365,
    696, 696, 696, 696, 696, 696, 696, 696, 696, 696, 400, 400, 838, 838, 838, 611,
    1000, 774, 762, 734, 830, 683, 683, 821, 837, 372, 556, 775, 637, 995, 837, 850,
    733, 850, 770, 720, 682, 812, 774, 1103, 771, 724, 725, 457, 365, 457, 838, 556,
    500, 675, 716, 593, 716, 678, 435, 716, 712, 343, 343, 665, 343, 1042, 712, 687,
    716, 716, 493, 595, 478, 712, 652, 924, 645, 652, 582, 712, 365, 712, 838,
];

/// Other characters, sorted: (character, regular, bold), thousandths of an em.
#[rustfmt::skip]
const OTHER: &[(char, u16, u16)] = &[
    ('\u{b0}', 500, 500),
    ('\u{b1}', 838, 838),
    ('\u{b2}', 401, 438),
    ('\u{b3}', 401, 438),
    ('\u{b5}', 636, 736),
    ('\u{b7}', 318, 380),
    ('\u{b9}', 401, 438),
    ('\u{bc}', 969, 1035),
    ('\u{bd}', 969, 1035),
    ('\u{be}', 969, 1035),
    ('\u{d7}', 838, 838),
    ('\u{df}', 630, 719),
    ('\u{e0}', 613, 675),
    ('\u{e4}', 613, 675),
    ('\u{e7}', 550, 593),
    ('\u{e8}', 615, 678),
    ('\u{e9}', 615, 678),
    ('\u{f6}', 612, 687),
    ('\u{fc}', 634, 712),
    ('\u{ff}', 592, 652),
    ('\u{16b}', 634, 712),
    ('\u{2b9}', 278, 302),
    ('\u{2c6}', 500, 500),
    ('\u{2dc}', 500, 500),
    ('\u{394}', 684, 774),
    ('\u{3a3}', 632, 683),
    ('\u{3a6}', 798, 850),
    ('\u{3a8}', 835, 850),
    ('\u{3a9}', 764, 850),
    ('\u{3b1}', 659, 687),
    ('\u{3b2}', 638, 716),
    ('\u{3b3}', 592, 681),
    ('\u{3b4}', 612, 687),
    ('\u{3b5}', 541, 557),
    ('\u{3b6}', 544, 591),
    ('\u{3b7}', 634, 712),
    ('\u{3b8}', 612, 687),
    ('\u{3ba}', 589, 710),
    ('\u{3bb}', 592, 633),
    ('\u{3bc}', 636, 736),
    ('\u{3bd}', 559, 681),
    ('\u{3be}', 558, 591),
    ('\u{3c0}', 690, 791),
    ('\u{3c1}', 635, 716),
    ('\u{3c3}', 634, 779),
    ('\u{3c4}', 602, 638),
    ('\u{3c6}', 660, 782),
    ('\u{3c7}', 578, 645),
    ('\u{3c8}', 713, 794),
    ('\u{3c9}', 837, 869),
    ('\u{1e8b}', 592, 645),
    ('\u{1e8d}', 592, 645),
    ('\u{1e8f}', 592, 652),
    ('\u{2013}', 556, 556),
    ('\u{2014}', 1000, 1000),
    ('\u{2016}', 500, 500),
    ('\u{2026}', 1000, 1000),
    ('\u{2032}', 227, 264),
    ('\u{2033}', 374, 447),
    ('\u{2044}', 167, 167),
    ('\u{2070}', 401, 438),
    ('\u{2074}', 401, 438),
    ('\u{2075}', 401, 438),
    ('\u{2076}', 401, 438),
    ('\u{2077}', 401, 438),
    ('\u{2078}', 401, 438),
    ('\u{2079}', 401, 438),
    ('\u{207a}', 528, 528),
    ('\u{207b}', 528, 528),
    ('\u{2190}', 1000, 1000),
    ('\u{2191}', 838, 838),
    ('\u{2192}', 1000, 1000),
    ('\u{2193}', 838, 838),
    ('\u{2202}', 517, 544),
    ('\u{2207}', 669, 697),
    ('\u{2208}', 871, 896),
    ('\u{2211}', 713, 718),
    ('\u{2212}', 838, 838),
    ('\u{221a}', 637, 667),
    ('\u{221e}', 833, 833),
    ('\u{222b}', 521, 610),
    ('\u{2248}', 838, 838),
    ('\u{2260}', 838, 838),
    ('\u{2261}', 838, 838),
    ('\u{2264}', 838, 838),
    ('\u{2265}', 838, 838),
    ('\u{22c5}', 318, 380),
];

/// Width of combining marks (U+0300–U+036F), thousandths of an em.
const COMBINING: u16 = 80;

/// Advance width of `c` in em.
pub fn char_width(c: char, bold: bool) -> f64 {
    let w = match c as u32 {
        0x20..=0x7e => {
            let i = c as usize - 0x20;
            if bold {
                ASCII_BOLD[i]
            } else {
                ASCII[i]
            }
        }
        0x300..=0x36f => COMBINING,
        _ => match OTHER.binary_search_by(|e| e.0.cmp(&c)) {
            Ok(i) if bold => OTHER[i].2,
            Ok(i) => OTHER[i].1,
            Err(_) => 1000,
        },
    };
    f64::from(w) / 1000.0
}

/// Estimated width (px) of `text` at `size` px (the CSS `font-size`), an upper bound for
/// the fonts of the module docs.
pub fn text_width(text: &str, size: f64, bold: bool) -> f64 {
    text.chars().map(|c| char_width(c, bold)).sum::<f64>() * size
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_sorted_and_widths_add_up() {
        assert!(OTHER.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(text_width("", 12.0, false), 0.0);
        // DejaVu's digits are 0.636 em wide, Liberation's 0.556: the larger counts
        assert!((text_width("10", 10.0, false) - 12.72).abs() < 1e-9);
        // a combining dot adds little, an unknown character a full em
        assert!((text_width("u\u{307}", 10.0, false) - 7.14).abs() < 1e-9);
        assert!((text_width("\u{4e00}", 10.0, false) - 10.0).abs() < 1e-9);
        assert!(text_width("ab", 10.0, true) > text_width("ab", 10.0, false));
    }
}
