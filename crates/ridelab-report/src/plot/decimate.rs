//! Reducing a long series to what a pixel column can show, without changing the picture.
//!
//! [`columns`] keeps, for each pixel column a polyline passes through, its first, lowest,
//! highest and last point, in their original order (the "M4" reduction of Jugel et al.,
//! "M4: a visualization-oriented time series data aggregation", VLDB 2014). Drawn with
//! their exact (sub-pixel) coordinates, these points rasterise to the same pixels as the
//! full series: no sample is skipped, a chattering signal keeps its whole band and a
//! steep flank stays a straight line instead of a staircase. Points are in pixel
//! coordinates, sorted by `x`.

/// The first, lowest, highest and last point of every pixel column (module docs).
pub fn columns(p: &[(f64, f64)]) -> Vec<(f64, f64)> {
    if p.len() <= 4 {
        return p.to_vec();
    }
    let mut keep: Vec<usize> = Vec::with_capacity(p.len().min(4096));
    let mut i = 0;
    while i < p.len() {
        let col = p[i].0.floor();
        let (first, mut last, mut lo, mut hi) = (i, i, i, i);
        let mut j = i + 1;
        while j < p.len() && p[j].0.floor() == col {
            if p[j].1 < p[lo].1 {
                lo = j;
            }
            if p[j].1 > p[hi].1 {
                hi = j;
            }
            last = j;
            j += 1;
        }
        let mut group = [first, lo, hi, last];
        group.sort_unstable();
        for k in group {
            if keep.last() != Some(&k) {
                keep.push(k);
            }
        }
        i = j;
    }
    keep.into_iter().map(|k| p[k]).collect()
}

/// A zero-order hold: each point held until the next one's `x`.
pub fn staircase(p: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(2 * p.len());
    for (i, &(x, y)) in p.iter().enumerate() {
        if i > 0 {
            out.push((x, p[i - 1].1));
        }
        out.push((x, y));
    }
    out
}

/// The vertical extent `(top, bottom)` (px) of a polyline in each pixel column, from
/// `x0` on, `n` columns; `None` where it does not pass. Segments crossing a column count
/// with the part inside it.
pub fn spans(p: &[(f64, f64)], x0: f64, n: usize) -> Vec<Option<(f64, f64)>> {
    let mut out: Vec<Option<(f64, f64)>> = vec![None; n];
    let mut put = |c: i64, y: f64| {
        if c >= 0 && (c as usize) < n {
            let e = &mut out[c as usize];
            *e = Some(match *e {
                None => (y, y),
                Some((a, b)) => (a.min(y), b.max(y)),
            });
        }
    };
    for (k, &(x, y)) in p.iter().enumerate() {
        put((x - x0).floor() as i64, y);
        if let Some(&(x2, y2)) = p.get(k + 1) {
            // the segment's values at the column boundaries it crosses
            let (c1, c2) = ((x - x0).floor() as i64, (x2 - x0).floor() as i64);
            if c2 > c1 && x2 > x {
                for c in c1 + 1..=c2 {
                    let xb = x0 + c as f64;
                    let yb = y + (y2 - y) * (xb - x) / (x2 - x);
                    put(c - 1, yb);
                    put(c, yb);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_extremes_of_every_column_in_order() {
        // 10 samples per pixel column, alternating ±(1 + k/1000)
        let p: Vec<(f64, f64)> = (0..1000)
            .map(|k| {
                let s = if k % 2 == 0 { 1.0 } else { -1.0 };
                (k as f64 * 0.1, s * (1.0 + k as f64 * 1e-3))
            })
            .collect();
        let c = columns(&p);
        assert!(c.len() <= 4 * 100, "{}", c.len());
        assert!(c.windows(2).all(|w| w[0].0 <= w[1].0));
        let max = |v: &[(f64, f64)]| v.iter().map(|q| q.1).fold(f64::MIN, f64::max);
        let min = |v: &[(f64, f64)]| v.iter().map(|q| q.1).fold(f64::MAX, f64::min);
        assert_eq!(max(&c), max(&p));
        assert_eq!(min(&c), min(&p));
        // the per-column extents are unchanged
        assert_eq!(spans(&c, 0.0, 100), spans(&p, 0.0, 100));
    }

    #[test]
    fn a_steep_flank_stays_a_line() {
        // a ramp of slope 10 px/px sampled 20 times per column: first and last of each
        // column are kept at their own x, so the polyline is the ramp itself
        let p: Vec<(f64, f64)> = (0..200)
            .map(|k| (k as f64 * 0.05, k as f64 * 0.5))
            .collect();
        let c = columns(&p);
        assert!(c.len() <= 20, "{}", c.len());
        assert!(c.iter().all(|q| (q.1 - 10.0 * q.0).abs() < 1e-9));
    }

    #[test]
    fn staircase_holds_each_value() {
        let s = staircase(&[(0.0, 1.0), (1.0, 2.0), (2.0, 0.0)]);
        assert_eq!(
            s,
            [(0.0, 1.0), (1.0, 1.0), (1.0, 2.0), (2.0, 2.0), (2.0, 0.0)]
        );
    }

    #[test]
    fn spans_include_crossing_segments() {
        let s = spans(&[(0.5, 0.0), (2.5, 20.0)], 0.0, 3);
        assert_eq!(s[0], Some((0.0, 5.0)));
        assert_eq!(s[1], Some((5.0, 15.0)));
        assert_eq!(s[2], Some((15.0, 20.0)));
    }
}
