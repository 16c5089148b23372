use super::*;

fn sine(n: usize, a: f64) -> Vec<(f64, f64)> {
    (0..n)
        .map(|k| {
            let t = k as f64 * 1e-3;
            (t, a * (2.0 * std::f64::consts::PI * t).sin())
        })
        .collect()
}

fn parse(svg: &str) -> roxmltree::Document<'_> {
    roxmltree::Document::parse(svg).expect("valid XML")
}

#[test]
fn a_figure_is_one_valid_svg_with_its_overlay_inside() {
    let p = Panel::xy(
        "sine & <cosine>",
        Axis::new("t (s)"),
        Axis::new("y (m)"),
        vec![Series::line("sin", Color(200, 0, 0), sine(10_001, 1.0))],
    );
    let r = Plot::row((600, 300), vec![(p.clone(), 2), (p, 1)])
        .title("title")
        .render("t")
        .unwrap();
    let doc = parse(&r.svg);
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert!(r.svg.contains("sine &amp; &lt;cosine&gt;"));
    // 10 001 samples reduced to at most 4 a pixel column
    let longest = root
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .map(|n| n.attribute("points").unwrap().split(' ').count())
        .max()
        .unwrap();
    assert!(longest <= 4 * 600, "{longest}");
    assert_eq!(
        root.descendants()
            .filter(|n| n.attribute("class") == Some("legend-box"))
            .count(),
        2
    );
    assert_eq!(
        root.descendants()
            .filter(|n| n.attribute("class") == Some("plot-area"))
            .count(),
        2
    );
}

#[test]
fn a_line_under_another_is_dashed_on_top_and_reported() {
    let a = Series::line("A", Color(200, 0, 0), sine(2000, 1e-3)).width(1.0);
    let b = Series::line("B", Color(0, 0, 200), sine(2000, 1.0));
    let c = Series::line("C", Color(0, 200, 0), sine(2000, 1e-3));
    let p = Panel::xy("p", Axis::new("t"), Axis::new("y"), vec![a, b, c]);
    let r = Plot::row((500, 300), vec![(p, 1)]).render("h").unwrap();
    assert_eq!(
        r.notes,
        [Note::Hidden {
            panel: "p".into(),
            place: String::new(),
            series: "A".into(),
            under: "C".into()
        }]
    );
    assert!(r.series_hidden("A"));
    assert_eq!(
        r.notes_text(),
        "Drawn dashed on top, as another line covers them at this scale: A (under C)."
    );
    // A is drawn last, dashed
    let doc = parse(&r.svg);
    let lines: Vec<_> = doc
        .descendants()
        .filter(|n| {
            n.has_tag_name("polyline") && n.attribute("points").is_some_and(|p| p.len() > 200)
        })
        .collect();
    let last = lines.last().unwrap();
    assert_eq!(last.attribute("stroke"), Some("#c80000"));
    assert!(last.attribute("stroke-dasharray").is_some());
}

#[test]
fn a_narrow_band_is_widened_and_reported() {
    let p = Panel::xy(
        "p",
        Axis::new("t").range(0.0, 10.0),
        Axis::new("y"),
        vec![Series::line("", Color::INK, sine(100, 1.0))],
    )
    .band(3.0, 3.05);
    let r = Plot::row((500, 300), vec![(p, 1)]).render("b").unwrap();
    assert!(
        matches!(r.notes[..], [Note::Widened { .. }]),
        "{:?}",
        r.notes
    );
    let p = Panel::xy("p", Axis::new("t").range(0.0, 10.0), Axis::new("y"), vec![]).band(3.0, 5.0);
    assert!(Plot::row((500, 300), vec![(p, 1)])
        .render("b")
        .unwrap()
        .notes
        .is_empty());
}

#[test]
fn legend_text_fits_its_box_by_the_width_bound() {
    let entries: Vec<Entry> = [
        "SMC (paper)",
        "HOSMC (tuned) — k1 = 3.937, k2 = 0.771",
        "passive",
    ]
    .iter()
    .map(|l| Entry {
        label: l.to_string(),
        color: Color::INK,
        glyph: Glyph::Line(2.0),
    })
    .collect();
    for avail in [150.0, 300.0, 1000.0] {
        let lay = legend_layout(&entries, avail);
        assert!(
            lay.width <= avail + 1e-9 || lay.font <= 8.0,
            "{} > {avail}",
            lay.width
        );
        for &(i, dx, _) in &lay.places {
            let right = PAD + dx + GLYPH_W + 6.0 + text_width(&entries[i].label, lay.font, false);
            assert!(right <= lay.width + 1e-9);
        }
    }
}

#[test]
fn bars_turn_logarithmic_when_values_span_decades() {
    let bar = |c: &str, v: f64| Bar::new(c, Color::INK, v, format!("{v}"));
    let p = Panel::bars(
        "CI",
        Axis::new("N/s").auto(),
        vec![
            bar("passive", 0.0),
            bar("SMC (paper)", 1958.0),
            bar("HOSMC (paper)", 44.3),
        ],
    );
    let r = Plot::row((400, 300), vec![(p, 1)]).render("c").unwrap();
    // decade labels on the y axis, the categories under the bars, "0" without a bar
    assert!(r.svg.contains("10²") && r.svg.contains("10³"), "{}", r.svg);
    assert!(r.svg.contains(">passive<") && r.svg.contains(">SMC (paper)<"));
    let doc = parse(&r.svg);
    let bars = doc
        .descendants()
        .filter(|n| n.has_tag_name("rect") && n.attribute("fill") == Some("#1e1e1e"))
        .count();
    assert_eq!(bars, 2);
}

#[test]
fn shared_legend_lists_each_label_once() {
    let s = |l: &str| Series::line(l, Color::INK, sine(10, 1.0));
    let a = Panel::xy(
        "a",
        Axis::new("t"),
        Axis::new("y"),
        vec![s("one"), s("two")],
    );
    let b = Panel::xy(
        "b",
        Axis::new("t"),
        Axis::new("y"),
        vec![s("one"), s("two")],
    );
    let r = Plot::row((600, 300), vec![(a, 1), (b, 1)])
        .shared_legend()
        .render("s")
        .unwrap();
    assert_eq!(r.svg.matches(">one<").count(), 1);
    assert_eq!(r.svg.matches("legend-box").count(), 1);
}

#[test]
fn scatter_matrix_draws_every_cloud() {
    let m = ScatterMatrix {
        size: 600,
        title: "front".into(),
        names: vec!["a (m)".into(), "b (N)".into(), "c".into()],
        clouds: vec![
            Cloud {
                label: "one".into(),
                color: Color(200, 0, 0),
                points: (1..20)
                    .map(|i| vec![i as f64, 100.0 / i as f64, 0.5])
                    .collect(),
            },
            Cloud {
                label: "two".into(),
                color: Color(0, 0, 200),
                points: (1..20)
                    .map(|i| vec![i as f64 * 2.0, 50.0 / i as f64, 0.7])
                    .collect(),
            },
        ],
        marks: vec![Mark {
            label: "paper".into(),
            color: Color::INK,
            point: vec![3.0, 3.0, 0.6],
            cross: true,
        }],
    };
    let r = m.render("m").unwrap();
    let doc = parse(&r.svg);
    assert_eq!(
        doc.descendants()
            .filter(|n| n.attribute("class") == Some("plot-area"))
            .count(),
        3
    );
    assert!(r.svg.contains(">paper<"));
}
