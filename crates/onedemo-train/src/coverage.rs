//! Where B's trajectories end, against where the demonstrations end (issue
//! 11 § 5): the picture that says why One-Demo works or fails on an env with
//! a goal space. One-Demo can only imitate a demo whose behaviour is in B;
//! for reaching tasks that is "B holds trajectories that end where the demo
//! ends". Distances are in the goal space, divided by its box's diagonal.

use onedemo_core::buffer::TrajectoryBuffer;
use onedemo_core::env::EnvSpec;
use onedemo_core::trajectory::Trajectory;
use std::fmt::Write as _;

/// Endings in the goal space.
#[derive(Debug, Clone, PartialEq)]
pub struct Endings {
    /// φ(s_T) of each trajectory of B.
    pub buffer: Vec<Vec<f32>>,
    /// φ(s_T) of each demonstration.
    pub demos: Vec<Vec<f32>>,
    /// The goal box (low, high).
    pub bounds: (Vec<f32>, Vec<f32>),
}

/// The coverage numbers of metrics.csv.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coverage {
    /// Median over demos of the distance from the demo's ending to the
    /// nearest ending in B (÷ diagonal).
    pub demo_nearest_end: f64,
    /// Median over B of the distance to the nearest other ending in B: the
    /// scale `demo_nearest_end` compares to.
    pub buffer_nearest_end: f64,
    /// Fraction of demos whose ending has a B ending within 5 % of the diagonal.
    pub demos_covered: f64,
}

impl Endings {
    /// The endings of `buffer` and `demos`, or `None` without a goal space.
    pub fn collect(
        spec: &EnvSpec,
        buffer: &TrajectoryBuffer,
        demos: &[&Trajectory],
    ) -> Option<Self> {
        if spec.goal_space.is_empty() {
            return None;
        }
        let end = |t: &Trajectory| spec.goal_of(t.obs(t.len()));
        Some(Self {
            buffer: buffer.iter().map(|(_, t)| end(t)).collect(),
            demos: demos.iter().map(|t| end(t)).collect(),
            bounds: spec.goal_bounds(),
        })
    }

    fn diagonal(&self) -> f64 {
        let (l, h) = &self.bounds;
        l.iter()
            .zip(h)
            .map(|(a, b)| f64::from(b - a).powi(2))
            .sum::<f64>()
            .sqrt()
            .max(1e-12)
    }

    /// ‖p − q‖ ÷ the diagonal.
    fn distance(&self, p: &[f32], q: &[f32]) -> f64 {
        p.iter()
            .zip(q)
            .map(|(a, b)| f64::from(a - b).powi(2))
            .sum::<f64>()
            .sqrt()
            / self.diagonal()
    }

    fn nearest(&self, p: &[f32], skip: Option<usize>) -> f64 {
        self.buffer
            .iter()
            .enumerate()
            .filter(|(j, _)| Some(*j) != skip)
            .map(|(_, q)| self.distance(p, q))
            .fold(f64::INFINITY, f64::min)
    }

    /// Median over demos of the distance (÷ diagonal) from demo i's ending
    /// to the ending of B's trajectory `neighbours[i]` (iteration order).
    pub fn neighbour_distance(&self, neighbours: &[usize]) -> f64 {
        let d: Vec<f64> = self
            .demos
            .iter()
            .zip(neighbours)
            .filter_map(|(p, j)| self.buffer.get(*j).map(|q| self.distance(p, q)))
            .collect();
        median(d)
    }

    /// The coverage numbers (NaN where undefined).
    pub fn coverage(&self) -> Coverage {
        let demo: Vec<f64> = self.demos.iter().map(|d| self.nearest(d, None)).collect();
        let own: Vec<f64> = (0..self.buffer.len())
            .map(|i| self.nearest(&self.buffer[i], Some(i)))
            .collect();
        let covered = demo.iter().filter(|d| **d <= 0.05).count();
        Coverage {
            demos_covered: if demo.is_empty() {
                f64::NAN
            } else {
                covered as f64 / demo.len() as f64
            },
            demo_nearest_end: median(demo),
            buffer_nearest_end: median(own),
        }
    }

    /// A scatter of the first two goal-space dimensions: B's endings as
    /// grey dots, the demos' as red crosses.
    pub fn to_svg(&self, title: &str) -> String {
        const S: f64 = 480.0;
        const M: f64 = 50.0;
        let (l, h) = &self.bounds;
        let (ax, ay) = (0, usize::from(l.len() > 1));
        let span = |k: usize| f64::from(h[k] - l[k]).max(1e-12);
        let px = |p: &[f32]| M + f64::from(p[ax] - l[ax]) / span(ax) * S;
        let py = |p: &[f32]| M + S - f64::from(p[ay] - l[ay]) / span(ay) * S;
        let mut s = String::new();
        let _ = write!(
            s,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{w}\" \
             font-family=\"sans-serif\" font-size=\"12\">\
             <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\
             <text x=\"{M}\" y=\"25\" font-size=\"14\">{title}</text>\
             <rect x=\"{M}\" y=\"{M}\" width=\"{S}\" height=\"{S}\" fill=\"none\" stroke=\"black\"/>",
            w = S + 2.0 * M,
            title = escape(title),
        );
        for p in &self.buffer {
            let _ = write!(
                s,
                "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"2.5\" fill=\"#555\" fill-opacity=\"0.5\"/>",
                px(p),
                py(p)
            );
        }
        for p in &self.demos {
            let (x, y) = (px(p), py(p));
            let _ = write!(
                s,
                "<path d=\"M{:.1},{:.1}L{:.1},{:.1}M{:.1},{:.1}L{:.1},{:.1}\" stroke=\"#d62728\" \
                 stroke-width=\"2.5\"/>",
                x - 6.0,
                y - 6.0,
                x + 6.0,
                y + 6.0,
                x - 6.0,
                y + 6.0,
                x + 6.0,
                y - 6.0
            );
        }
        let _ = writeln!(
            s,
            "<text x=\"{M}\" y=\"{:.0}\">goal-space entry {ax}: [{:.2}, {:.2}] →   entry {ay}: \
             [{:.2}, {:.2}] ↑   grey: {} endings in B, red ×: {} demos</text></svg>",
            S + M + 30.0,
            l[ax],
            h[ax],
            l[ay],
            h[ay],
            self.buffer.len(),
            self.demos.len()
        );
        s
    }
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The median (NaN for none).
pub(crate) fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let k = v.len() / 2;
    if v.len() % 2 == 1 {
        v[k]
    } else {
        0.5 * (v[k - 1] + v[k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn endings(buffer: Vec<Vec<f32>>, demos: Vec<Vec<f32>>) -> Endings {
        Endings {
            buffer,
            demos,
            bounds: (vec![0.0, 0.0], vec![3.0, 4.0]),
        }
    }

    #[test]
    fn coverage_measures_distance_to_the_nearest_ending() {
        // Diagonal 5.
        let e = endings(
            vec![vec![0.0, 0.0], vec![3.0, 4.0], vec![0.0, 0.5]],
            vec![vec![0.0, 0.1], vec![3.0, 0.0]],
        );
        let c = e.coverage();
        // Demo 0: 0.1 / 5 = 0.02 (covered); demo 1: 3 / 5 = 0.6.
        assert!((c.demo_nearest_end - 0.31).abs() < 1e-6, "{c:?}");
        assert_eq!(c.demos_covered, 0.5);
        // B: 0.5/5, 4.5/5 → nearest 0.1, 0.1 (to 0), and (3,4)'s nearest (0,0.5) = √(9+12.25)/5.
        assert!((c.buffer_nearest_end - 0.1).abs() < 1e-6, "{c:?}");
        // z-neighbours: demo 0 → B's (3, 4) (√(9 + 15.21)/5), demo 1 → B's (0, 0) (3/5).
        let n = e.neighbour_distance(&[1, 0]);
        let expect = 0.5 * ((9.0f64 + 3.9f64.powi(2)).sqrt() / 5.0 + 0.6);
        assert!((n - expect).abs() < 1e-6, "{n} vs {expect}");
        assert!(e.neighbour_distance(&[]).is_nan());
        let svg = e.to_svg("a <test>");
        assert!(svg.starts_with("<svg") && svg.contains("a &lt;test&gt;"));
        assert_eq!(svg.matches("<circle").count(), 3);
        assert_eq!(svg.matches("stroke=\"#d62728\"").count(), 2);
    }

    #[test]
    fn no_demos_or_buffer_gives_nan() {
        let e = endings(vec![], vec![]);
        let c = e.coverage();
        assert!(c.demo_nearest_end.is_nan() && c.demos_covered.is_nan());
    }
}
