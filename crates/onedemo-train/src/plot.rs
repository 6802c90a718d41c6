//! Learning curves (and paths) as SVG and PNG, drawn by `plotters`: curves
//! with optional confidence bands, faint per-seed lines, dashed reference
//! lines (the baselines) and a legend beside the plot. The PNG's text is
//! DejaVu Sans, embedded (`assets/fonts/`), so it renders the same on every
//! machine.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// A curve: (x, y) points, optionally a shaded band (x, low, high).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend name; empty for no legend entry.
    pub name: String,
    /// The points, drawn in order (non-finite ones are skipped).
    pub points: Vec<(f64, f64)>,
    /// A confidence band drawn under the line.
    pub band: Vec<(f64, f64, f64)>,
    /// Drawn thin and pale (individual seeds under a mean).
    pub faint: bool,
    /// Palette index (series with the same index share a colour).
    pub colour: usize,
    /// Drawn as these markers at its points instead of a line (paths'
    /// starts and ends, goals).
    pub marker: Option<Marker>,
}

/// A point marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// ● (a path's start).
    Circle,
    /// ■ (a path's end).
    Square,
    /// × (a goal or target).
    Cross,
    /// A large ring (the goal the demonstration's task poses).
    Ring,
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
            marker: None,
        }
    }

    /// Markers at `points`, in palette colour `colour`.
    pub fn markers(name: &str, points: Vec<(f64, f64)>, marker: Marker, colour: usize) -> Self {
        Self {
            marker: Some(marker),
            colour,
            ..Self::line(name, points)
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
    /// A plane (paths in x–y): both axes padded to hold every point, x not
    /// forced to start at 0 as a learning curve's.
    pub plane: bool,
}

/// Why a chart could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("plot `{title}`: {what}")]
pub struct PlotError {
    /// The chart's title.
    pub title: String,
    /// What failed (plotters' message).
    pub what: String,
}

const W: u32 = 860;
const H: u32 = 520;
/// Width of the legend column right of the plot.
const LEGEND: u32 = 180;
pub(crate) const FONT: &str = "sans-serif";

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];
/// Reference lines: expert, BC, random, then more.
const REF_PALETTE: [RGBColor; 4] = [
    RGBColor(0, 0, 0),
    RGBColor(214, 39, 40),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
];

/// DejaVu Sans for the bitmap backend (and text extents in SVG), registered
/// once per process.
pub(crate) fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    static DEJAVU: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
    ONCE.call_once(|| {
        // The embedded file is a valid TrueType font (test below).
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, DEJAVU);
    });
}

/// The axes' ranges.
struct Frame {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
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
    fn colour(&self, i: usize) -> RGBColor {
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
        let range = |v: Vec<f64>| {
            let v: Vec<f64> = v.into_iter().filter(|x| x.is_finite()).collect();
            let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            match (lo.is_finite(), hi - lo < 1e-12) {
                (false, _) => (0.0, 1.0),
                (true, true) => (lo - 0.5, hi + 0.5),
                (true, false) => (lo, hi),
            }
        };
        let (x0, x1) = range(xs);
        let (y0, y1) = range(ys);
        let pad = 0.05 * (y1 - y0);
        if self.plane {
            let pad_x = 0.05 * (x1 - x0);
            return Frame {
                x0: x0 - pad_x,
                x1: x1 + pad_x,
                y0: y0 - pad,
                y1: y1 + pad,
            };
        }
        Frame {
            x0: x0.min(0.0),
            x1,
            y0: y0 - pad,
            y1: y1 + pad,
        }
    }

    /// The plotted ranges `[x0, x1, y0, y1]`: every finite point lies in them.
    pub fn ranges(&self) -> [f64; 4] {
        let f = self.frame();
        [f.x0, f.x1, f.y0, f.y1]
    }

    /// Draws the chart on `root` (any plotters backend).
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        // A plane's legend names markers and a distance: a wider column.
        let legend_width = if self.plane { LEGEND + 60 } else { LEGEND };
        let (plot, legend) = root.split_horizontally(W - legend_width);
        let f = self.frame();
        let mut chart = ChartBuilder::on(&plot)
            .caption(&self.title, (FONT, 16))
            .margin(12)
            .x_label_area_size(46)
            .y_label_area_size(70)
            .build_cartesian_2d(f.x0..f.x1, f.y0..f.y1)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .x_labels(6)
            .y_labels(6)
            .x_label_formatter(&|v| label(*v))
            .y_label_formatter(&|v| label(*v))
            .label_style((FONT, 12))
            .axis_desc_style((FONT, 13))
            .bold_line_style(RGBColor(225, 225, 225))
            .light_line_style(RGBColor(245, 245, 245))
            .draw()?;
        for (i, s) in self.series.iter().enumerate() {
            let finite =
                |p: &&(f64, f64, f64)| p.0.is_finite() && p.1.is_finite() && p.2.is_finite();
            let band: Vec<&(f64, f64, f64)> = s.band.iter().filter(finite).collect();
            if band.len() > 1 {
                let mut outline: Vec<(f64, f64)> =
                    band.iter().map(|(x, _, hi)| (*x, *hi)).collect();
                outline.extend(band.iter().rev().map(|(x, lo, _)| (*x, *lo)));
                chart.draw_series(std::iter::once(Polygon::new(
                    outline,
                    self.colour(i).mix(0.18).filled(),
                )))?;
            }
        }
        for (k, (_, y)) in self
            .references
            .iter()
            .enumerate()
            .filter(|(_, r)| r.1.is_finite())
        {
            let style = REF_PALETTE[k % REF_PALETTE.len()].stroke_width(1);
            chart.draw_series(DashedLineSeries::new([(f.x0, *y), (f.x1, *y)], 6, 4, style))?;
        }
        for (i, s) in self.series.iter().enumerate() {
            if let Some(m) = s.marker {
                let c = self.colour(i);
                let finite = s
                    .points
                    .iter()
                    .filter(|(x, y)| x.is_finite() && y.is_finite());
                for &(x, y) in finite {
                    match m {
                        Marker::Circle => {
                            chart.draw_series(std::iter::once(Circle::new(
                                (x, y),
                                4,
                                c.filled(),
                            )))?;
                        }
                        Marker::Square => {
                            chart.draw_series(std::iter::once(
                                EmptyElement::at((x, y))
                                    + Rectangle::new([(-4, -4), (4, 4)], c.filled()),
                            ))?;
                        }
                        Marker::Cross => {
                            chart.draw_series(std::iter::once(Cross::new(
                                (x, y),
                                5,
                                c.stroke_width(2),
                            )))?;
                        }
                        Marker::Ring => {
                            chart.draw_series(std::iter::once(Circle::new(
                                (x, y),
                                9,
                                c.stroke_width(3),
                            )))?;
                        }
                    }
                }
                continue;
            }
            let style = if s.faint {
                self.colour(i).mix(0.35).stroke_width(1)
            } else {
                self.colour(i).stroke_width(2)
            };
            // A non-finite point breaks the line (NaN scores are not drawn).
            for run in s.points.split(|(x, y)| !(x.is_finite() && y.is_finite())) {
                chart.draw_series(LineSeries::new(run.iter().copied(), style))?;
            }
        }
        self.draw_legend(&legend)
    }

    /// The legend column: one entry per named series, then the references.
    fn draw_legend<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let line = |y: i32, style: ShapeStyle, dashed: bool| {
            if dashed {
                [(4, y), (10, y), (14, y), (20, y), (24, y)]
                    .chunks(2)
                    .filter(|c| c.len() == 2)
                    .try_for_each(|c| area.draw(&PathElement::new(c.to_vec(), style)))
            } else {
                area.draw(&PathElement::new(vec![(4, y), (24, y)], style))
            }
        };
        let mut y = 50;
        for (i, s) in self
            .series
            .iter()
            .enumerate()
            .filter(|(_, s)| !s.name.is_empty())
        {
            let c = self.colour(i);
            match s.marker {
                None => line(y, c.stroke_width(2), false)?,
                Some(Marker::Circle) => area.draw(&Circle::new((14, y), 4, c.filled()))?,
                Some(Marker::Square) => {
                    area.draw(&Rectangle::new([(10, y - 4), (18, y + 4)], c.filled()))?
                }
                Some(Marker::Cross) => area.draw(&Cross::new((14, y), 5, c.stroke_width(2)))?,
                Some(Marker::Ring) => area.draw(&Circle::new((14, y), 7, c.stroke_width(3)))?,
            }
            area.draw(&Text::new(s.name.clone(), (30, y - 7), (FONT, 12)))?;
            y += 20;
        }
        for (k, (name, v)) in self.references.iter().enumerate() {
            let style = REF_PALETTE[k % REF_PALETTE.len()].stroke_width(1);
            line(y, style, true)?;
            area.draw(&Text::new(
                format!("{name} ({})", label(*v)),
                (30, y - 7),
                (FONT, 12),
            ))?;
            y += 20;
        }
        Ok(())
    }

    fn error(&self, what: impl std::fmt::Display) -> PlotError {
        PlotError {
            title: self.title.clone(),
            what: what.to_string(),
        }
    }

    /// The chart as an SVG document.
    pub fn to_svg(&self) -> Result<String, PlotError> {
        register_font();
        let mut s = String::new();
        {
            let root = SVGBackend::with_string(&mut s, (W, H)).into_drawing_area();
            self.draw(&root).map_err(|e| self.error(e))?;
            root.present().map_err(|e| self.error(e))?;
        }
        Ok(s)
    }

    /// The chart as a PNG image (RGB, 8 bits).
    pub fn to_png(&self) -> Result<Vec<u8>, PlotError> {
        register_font();
        let mut px = vec![255u8; (W * H * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut px, (W, H)).into_drawing_area();
            self.draw(&root).map_err(|e| self.error(e))?;
            root.present().map_err(|e| self.error(e))?;
        }
        let mut out = vec![];
        let mut enc = png::Encoder::new(&mut out, W, H);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| self.error(e))?;
        w.write_image_data(&px).map_err(|e| self.error(e))?;
        w.finish().map_err(|e| self.error(e))?;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart() -> Chart {
        let mut band = Series::line("mean", vec![(0.0, -0.8), (10.0, -0.4), (20.0, -0.3)]);
        band.band = vec![(0.0, -0.9, -0.7), (10.0, -0.5, -0.3), (20.0, -0.4, -0.2)];
        Chart {
            title: "t <1>".into(),
            x_label: "steps".into(),
            y_label: "score".into(),
            series: vec![
                Series::line("a", vec![(0.0, -1.0), (10.0, -0.5), (20.0, f64::NAN)]),
                band,
            ],
            references: vec![("expert".into(), 0.0), ("random".into(), -1.2)],
            plane: false,
        }
    }

    #[test]
    fn svg_is_well_formed_and_escapes_text() {
        let svg = chart().to_svg().expect("svg");
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("t &lt;1&gt;") && svg.contains("expert (0)"));
        assert!(!svg.contains("NaN"));
    }

    #[test]
    fn png_decodes_to_the_chart_size_with_ink_and_text() {
        let bytes = chart().to_png().expect("png");
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().expect("png header");
        let mut buf = vec![0; reader.output_buffer_size().expect("size")];
        let info = reader.next_frame(&mut buf).expect("frame");
        assert_eq!((info.width, info.height), (W, H));
        assert!(buf.iter().any(|v| *v < 100), "nothing drawn");
        // The legend column holds anti-aliased text: grey levels, not only
        // the colours of lines.
        let legend_greys = (0..H as usize)
            .flat_map(|y| ((W - LEGEND) as usize..W as usize).map(move |x| (y, x)))
            .filter(|(y, x)| {
                let p = &buf[(y * W as usize + x) * 3..][..3];
                p[0] == p[1] && p[1] == p[2] && p[0] > 30 && p[0] < 220
            })
            .count();
        assert!(
            legend_greys > 50,
            "no rendered text in the legend ({legend_greys})"
        );
    }

    #[test]
    fn an_empty_chart_still_draws() {
        let c = Chart {
            title: "empty".into(),
            x_label: String::new(),
            y_label: String::new(),
            series: vec![],
            references: vec![],
            plane: false,
        };
        assert!(c.to_svg().is_ok() && c.to_png().is_ok());
    }
}
