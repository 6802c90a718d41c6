//! Learning-curve plots as SVG (text) and PNG (a small rasteriser with an
//! 8×8 bitmap font): no plotting or font dependency, identical layout.

use font8x8::UnicodeFonts as _;

/// A curve: (x, y) points, optionally a shaded band (x, low, high).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend name; empty for no legend entry.
    pub name: String,
    /// The points, in x order.
    pub points: Vec<(f64, f64)>,
    /// A confidence band drawn under the line.
    pub band: Vec<(f64, f64, f64)>,
    /// Drawn thin and pale (individual seeds under a mean).
    pub faint: bool,
    /// Palette index (series with the same index share a colour).
    pub colour: usize,
}

impl Series {
    /// A plain line, coloured by its position.
    pub fn line(name: &str, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
            band: vec![],
            faint: false,
            colour: usize::MAX,
        }
    }
}

/// A chart: curves against x and horizontal reference lines.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Dashed horizontal lines (name, y): the baselines.
    pub references: Vec<(String, f64)>,
}

const W: usize = 860;
const H: usize = 520;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 190.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 60.0;

const PALETTE: [(u8, u8, u8); 8] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
];
/// Reference lines: expert, BC, random, then more.
const REF_PALETTE: [(u8, u8, u8); 4] = [(0, 0, 0), (214, 39, 40), (127, 127, 127), (188, 189, 34)];

struct Frame {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Frame {
    fn px(&self, x: f64) -> f64 {
        LEFT + (x - self.x0) / (self.x1 - self.x0) * (W as f64 - LEFT - RIGHT)
    }
    fn py(&self, y: f64) -> f64 {
        TOP + (self.y1 - y) / (self.y1 - self.y0) * (H as f64 - TOP - BOTTOM)
    }
}

/// Round tick positions covering [lo, hi].
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-12);
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 6.0)
        .unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut out = vec![];
    while t <= hi + 1e-9 * span {
        out.push(if t.abs() < 1e-12 * step { 0.0 } else { t });
        t += step;
    }
    out
}

fn label(v: f64) -> String {
    let a = v.abs();
    if a >= 1e4 {
        format!("{:.0}k", v / 1e3)
    } else if a >= 10.0 || v == 0.0 {
        format!("{v:.0}")
    } else if a >= 0.1 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
    }
}

impl Chart {
    fn colour(&self, i: usize) -> (u8, u8, u8) {
        let c = self.series[i].colour;
        PALETTE[if c == usize::MAX { i } else { c } % PALETTE.len()]
    }

    fn frame(&self) -> Frame {
        let mut xs = vec![];
        let mut ys = vec![];
        for s in &self.series {
            for (x, y) in &s.points {
                xs.push(*x);
                ys.push(*y);
            }
            for (x, lo, hi) in &s.band {
                xs.push(*x);
                ys.extend([*lo, *hi]);
            }
        }
        ys.extend(self.references.iter().map(|r| r.1));
        let finite = |v: &Vec<f64>| {
            v.iter()
                .copied()
                .filter(|x| x.is_finite())
                .collect::<Vec<_>>()
        };
        let (xs, ys) = (finite(&xs), finite(&ys));
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (mut x0, mut x1) = if xs.is_empty() {
            (0.0, 1.0)
        } else {
            (min(&xs), max(&xs))
        };
        let (mut y0, mut y1) = if ys.is_empty() {
            (0.0, 1.0)
        } else {
            (min(&ys), max(&ys))
        };
        if x1 - x0 < 1e-12 {
            x0 -= 0.5;
            x1 += 0.5;
        }
        if y1 - y0 < 1e-12 {
            y0 -= 0.5;
            y1 += 0.5;
        }
        let pad = 0.05 * (y1 - y0);
        Frame {
            x0: x0.min(0.0),
            x1,
            y0: y0 - pad,
            y1: y1 + pad,
        }
    }

    /// The chart as an SVG document.
    pub fn to_svg(&self) -> String {
        use std::fmt::Write as _;
        let f = self.frame();
        let mut s = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" font-family=\"sans-serif\" font-size=\"12\">\n\
<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
        );
        let (pl, pr, pt, pb) = (LEFT, W as f64 - RIGHT, TOP, H as f64 - BOTTOM);
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">{}</text>",
            (pl + pr) / 2.0,
            escape(&self.title)
        );
        for t in ticks(f.x0, f.x1) {
            let x = f.px(t);
            let _ = writeln!(
                s,
                "<line x1=\"{x:.1}\" y1=\"{pt}\" x2=\"{x:.1}\" y2=\"{pb}\" stroke=\"#eee\"/><text x=\"{x:.1}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
                pb + 16.0,
                label(t)
            );
        }
        for t in ticks(f.y0, f.y1) {
            let y = f.py(t);
            let _ = writeln!(
                s,
                "<line x1=\"{pl}\" y1=\"{y:.1}\" x2=\"{pr}\" y2=\"{y:.1}\" stroke=\"#eee\"/><text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
                pl - 6.0,
                y + 4.0,
                label(t)
            );
        }
        let _ = writeln!(
            s,
            "<rect x=\"{pl}\" y=\"{pt}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>",
            pr - pl,
            pb - pt
        );
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            (pl + pr) / 2.0,
            H as f64 - 18.0,
            escape(&self.x_label)
        );
        let _ = writeln!(
            s,
            "<text transform=\"translate(18,{}) rotate(-90)\" text-anchor=\"middle\">{}</text>",
            (pt + pb) / 2.0,
            escape(&self.y_label)
        );
        let mut legend = vec![];
        for (i, (name, y)) in self.references.iter().enumerate() {
            let (r, g, b) = REF_PALETTE[i % REF_PALETTE.len()];
            if y.is_finite() {
                let yy = f.py(*y);
                let _ = writeln!(
                    s,
                    "<line x1=\"{pl}\" y1=\"{yy:.1}\" x2=\"{pr}\" y2=\"{yy:.1}\" stroke=\"rgb({r},{g},{b})\" stroke-dasharray=\"6 4\" stroke-width=\"1.5\"/>"
                );
            }
            legend.push((name.clone(), (r, g, b), true));
        }
        for (i, ser) in self.series.iter().enumerate() {
            let (r, g, b) = self.colour(i);
            if !ser.band.is_empty() {
                let mut d = String::new();
                for (k, (x, _, hi)) in ser.band.iter().enumerate() {
                    let _ = write!(
                        d,
                        "{}{:.1},{:.1} ",
                        if k == 0 { "M" } else { "L" },
                        f.px(*x),
                        f.py(*hi)
                    );
                }
                for (x, lo, _) in ser.band.iter().rev() {
                    let _ = write!(d, "L{:.1},{:.1} ", f.px(*x), f.py(*lo));
                }
                let _ = writeln!(
                    s,
                    "<path d=\"{d}Z\" fill=\"rgb({r},{g},{b})\" fill-opacity=\"0.2\"/>"
                );
            }
            let pts: Vec<String> = ser
                .points
                .iter()
                .filter(|(_, y)| y.is_finite())
                .map(|(x, y)| format!("{:.1},{:.1}", f.px(*x), f.py(*y)))
                .collect();
            let (width, opacity) = if ser.faint { (1.0, 0.35) } else { (2.0, 1.0) };
            let _ = writeln!(
                s,
                "<polyline points=\"{}\" fill=\"none\" stroke=\"rgb({r},{g},{b})\" stroke-width=\"{width}\" stroke-opacity=\"{opacity}\"/>",
                pts.join(" ")
            );
            if !ser.name.is_empty() {
                legend.push((ser.name.clone(), (r, g, b), false));
            }
        }
        for (k, (name, (r, g, b), dashed)) in legend.iter().enumerate() {
            let y = pt + 14.0 + 18.0 * k as f64;
            let dash = if *dashed {
                " stroke-dasharray=\"6 4\""
            } else {
                ""
            };
            let _ = writeln!(
                s,
                "<line x1=\"{}\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"rgb({r},{g},{b})\" stroke-width=\"2\"{dash}/><text x=\"{}\" y=\"{}\">{}</text>",
                pr + 12.0,
                pr + 36.0,
                pr + 42.0,
                y + 4.0,
                escape(name)
            );
        }
        s.push_str("</svg>\n");
        s
    }

    /// The chart as a PNG image (RGB, 8 bit).
    pub fn to_png(&self) -> Vec<u8> {
        let f = self.frame();
        let mut c = Canvas::new();
        let (pl, pr, pt, pb) = (LEFT, W as f64 - RIGHT, TOP, H as f64 - BOTTOM);
        c.text_centered(&self.title, (pl + pr) / 2.0, 14.0, (0, 0, 0));
        for t in ticks(f.x0, f.x1) {
            let x = f.px(t);
            c.line(x, pt, x, pb, (235, 235, 235), 1.0, false);
            c.text_centered(&label(t), x, pb + 8.0, (0, 0, 0));
        }
        for t in ticks(f.y0, f.y1) {
            let y = f.py(t);
            c.line(pl, y, pr, y, (235, 235, 235), 1.0, false);
            let l = label(t);
            c.text(&l, pl - 6.0 - 8.0 * l.len() as f64, y - 4.0, (0, 0, 0));
        }
        c.text_centered(&self.x_label, (pl + pr) / 2.0, H as f64 - 24.0, (0, 0, 0));
        c.text(&self.y_label, 4.0, pt - 16.0, (0, 0, 0));
        let mut legend = vec![];
        for (i, (name, y)) in self.references.iter().enumerate() {
            let col = REF_PALETTE[i % REF_PALETTE.len()];
            if y.is_finite() {
                c.line(pl, f.py(*y), pr, f.py(*y), col, 1.5, true);
            }
            legend.push((name.clone(), col, true));
        }
        for (i, ser) in self.series.iter().enumerate() {
            let col = self.colour(i);
            for (x, lo, hi) in &ser.band {
                let pale = blend(col, 0.2);
                c.line(f.px(*x), f.py(*lo), f.px(*x), f.py(*hi), pale, 3.0, false);
            }
            let width = if ser.faint { 1.0 } else { 2.0 };
            let col_line = if ser.faint { blend(col, 0.4) } else { col };
            let pts: Vec<_> = ser.points.iter().filter(|p| p.1.is_finite()).collect();
            for w in pts.windows(2) {
                c.line(
                    f.px(w[0].0),
                    f.py(w[0].1),
                    f.px(w[1].0),
                    f.py(w[1].1),
                    col_line,
                    width,
                    false,
                );
            }
            if !ser.name.is_empty() {
                legend.push((ser.name.clone(), col, false));
            }
        }
        c.rect(pl, pt, pr, pb);
        for (k, (name, col, dashed)) in legend.iter().enumerate() {
            let y = pt + 14.0 + 18.0 * k as f64;
            c.line(pr + 12.0, y, pr + 36.0, y, *col, 2.0, *dashed);
            c.text(name, pr + 42.0, y - 4.0, (0, 0, 0));
        }
        c.encode()
    }
}

fn blend((r, g, b): (u8, u8, u8), alpha: f64) -> (u8, u8, u8) {
    let mix = |v: u8| (255.0 - alpha * (255.0 - f64::from(v))).round() as u8;
    (mix(r), mix(g), mix(b))
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

struct Canvas {
    px: Vec<u8>,
}

impl Canvas {
    fn new() -> Self {
        Self {
            px: vec![255; W * H * 3],
        }
    }

    fn put(&mut self, x: i64, y: i64, (r, g, b): (u8, u8, u8)) {
        if x >= 0 && y >= 0 && (x as usize) < W && (y as usize) < H {
            let i = (y as usize * W + x as usize) * 3;
            self.px[i..i + 3].copy_from_slice(&[r, g, b]);
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn line(
        &mut self,
        x0: f64,
        y0: f64,
        x1: f64,
        y1: f64,
        col: (u8, u8, u8),
        width: f64,
        dashed: bool,
    ) {
        if ![x0, y0, x1, y1].iter().all(|v| v.is_finite()) {
            return;
        }
        let len = ((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt();
        let n = (len.ceil() as usize).max(1);
        let r = (width / 2.0).max(0.5);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            if dashed && (t * len) % 10.0 > 6.0 {
                continue;
            }
            let (x, y) = (x0 + t * (x1 - x0), y0 + t * (y1 - y0));
            let ri = r.ceil() as i64;
            for dy in -ri..=ri {
                for dx in -ri..=ri {
                    if ((dx * dx + dy * dy) as f64) <= r * r + 0.25 {
                        self.put(x.round() as i64 + dx, y.round() as i64 + dy, col);
                    }
                }
            }
        }
    }

    fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64) {
        let k = (0, 0, 0);
        self.line(x0, y0, x1, y0, k, 1.0, false);
        self.line(x0, y1, x1, y1, k, 1.0, false);
        self.line(x0, y0, x0, y1, k, 1.0, false);
        self.line(x1, y0, x1, y1, k, 1.0, false);
    }

    fn text(&mut self, s: &str, x: f64, y: f64, col: (u8, u8, u8)) {
        for (i, ch) in s.chars().enumerate() {
            let glyph = font8x8::BASIC_FONTS
                .get(ch)
                .or_else(|| font8x8::LATIN_FONTS.get(ch))
                .unwrap_or([0; 8]);
            for (row, bits) in glyph.iter().enumerate() {
                for bit in 0..8 {
                    if bits & (1 << bit) != 0 {
                        self.put(x as i64 + 8 * i as i64 + bit, y as i64 + row as i64, col);
                    }
                }
            }
        }
    }

    fn text_centered(&mut self, s: &str, cx: f64, y: f64, col: (u8, u8, u8)) {
        self.text(s, cx - 4.0 * s.chars().count() as f64, y, col);
    }

    fn encode(&self) -> Vec<u8> {
        let mut out = vec![];
        {
            let mut enc = png::Encoder::new(&mut out, W as u32, H as u32);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            // Writing into a Vec cannot fail for a correctly sized image.
            if let Ok(mut w) = enc.write_header() {
                let _ = w.write_image_data(&self.px);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart() -> Chart {
        Chart {
            title: "t <1>".into(),
            x_label: "steps".into(),
            y_label: "score".into(),
            series: vec![Series::line(
                "a",
                vec![(0.0, -1.0), (10.0, -0.5), (20.0, f64::NAN)],
            )],
            references: vec![("expert".into(), 0.0), ("random".into(), -1.2)],
        }
    }

    #[test]
    fn svg_is_well_formed_and_escapes_text() {
        let svg = chart().to_svg();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("t &lt;1&gt;") && svg.contains("expert"));
        assert!(!svg.contains("NaN"));
    }

    #[test]
    fn png_decodes_to_the_chart_size_with_ink() {
        let bytes = chart().to_png();
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().expect("png header");
        let mut buf = vec![0; reader.output_buffer_size().expect("size")];
        let info = reader.next_frame(&mut buf).expect("frame");
        assert_eq!((info.width, info.height), (W as u32, H as u32));
        assert!(buf.iter().any(|v| *v < 100), "nothing drawn");
    }

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        let t = ticks(0.0, 1.0);
        assert_eq!(t.len(), 6);
        assert!(t[0] == 0.0 && (t[5] - 1.0).abs() < 1e-9);
        let t = ticks(-1.13, 0.02);
        assert!(t.first().is_some_and(|v| *v >= -1.13) && t.len() >= 3);
    }
}
