//! The 2-D pictures of the planar tasks (issue 30): the point tasks and
//! cylinder seen from above — the arena's walls, the goals (the posed one
//! ringed), the bodies and a fading trail of where they were — and the
//! pendulum seen from the front. Plain software drawing on a
//! [`Frame`]: antialiased discs and strokes, no font, no dependency; the same
//! state gives the same pixels on every machine.

use crate::scene::ARENA_HALF;
use onedemo_core::render::{Camera, Frame, RenderError, RenderSpec};
use std::collections::VecDeque;

/// Background, walls and the body colours (a colour-blind-safe set: Wong,
/// Nature Methods 2011).
pub(crate) mod colour {
    /// The arena's floor.
    pub const FLOOR: [u8; 3] = [250, 250, 247];
    /// Outside the arena.
    pub const OUTSIDE: [u8; 3] = [214, 214, 210];
    /// Walls and grid.
    pub const WALL: [u8; 3] = [60, 60, 60];
    /// The agent.
    pub const AGENT: [u8; 3] = [0, 114, 178];
    /// The goal the task poses.
    pub const POSED: [u8; 3] = [0, 158, 115];
    /// The goals it does not pose.
    pub const OTHER: [u8; 3] = [170, 170, 170];
    /// A moving target or a pushed object.
    pub const OBJECT: [u8; 3] = [230, 159, 0];
    /// Point-chase's target.
    pub const TARGET: [u8; 3] = [213, 94, 0];
}

/// How many past positions a trail keeps (0.5 s at 100 Hz).
pub(crate) const TRAIL_LEN: usize = 50;

/// The recent positions of each body, oldest first; cleared at reset.
#[derive(Debug, Clone, Default)]
pub(crate) struct Trail {
    bodies: Vec<VecDeque<[f32; 2]>>,
}

impl Trail {
    /// Forgets everything (at reset) and records the start.
    pub(crate) fn restart(&mut self, positions: &[[f32; 2]]) {
        self.bodies = positions.iter().map(|p| VecDeque::from(vec![*p])).collect();
    }

    /// Records the bodies' positions after a step.
    pub(crate) fn push(&mut self, positions: &[[f32; 2]]) {
        for (trail, p) in self.bodies.iter_mut().zip(positions) {
            if trail.len() == TRAIL_LEN {
                trail.pop_front();
            }
            trail.push_back(*p);
        }
    }

    /// Body `k`'s trail, oldest first.
    pub(crate) fn of(&self, k: usize) -> Option<&VecDeque<[f32; 2]>> {
        self.bodies.get(k)
    }
}

/// Refuses named cameras (the planar tasks have one view) and bad sizes.
pub(crate) fn check_planar(env: &str, spec: &RenderSpec) -> Result<(), RenderError> {
    spec.check()?;
    match &spec.camera {
        Camera::Default => Ok(()),
        Camera::Named(name) => Err(RenderError::UnknownCamera {
            env: env.to_string(),
            camera: name.clone(),
            known: "default".to_string(),
        }),
    }
}

/// A frame with a world-to-pixel map: the square [−half, half]² centred in
/// the frame with a 5% margin, y up.
pub(crate) struct Canvas {
    /// The picture.
    pub frame: Frame,
    scale: f32,
    cx: f32,
    cy: f32,
}

impl Canvas {
    /// A blank canvas showing [−half, half]².
    pub(crate) fn new(spec: &RenderSpec, half: f32) -> Self {
        let (w, h) = (spec.width as f32, spec.height as f32);
        Self {
            frame: Frame::filled(spec.width, spec.height, colour::OUTSIDE),
            scale: w.min(h) / (2.0 * half * 1.05),
            cx: w / 2.0,
            cy: h / 2.0,
        }
    }

    /// The arena of the point tasks: the floor, a grid every 0.5 m, the walls.
    pub(crate) fn arena() -> impl Fn(&mut Canvas) {
        |c: &mut Canvas| {
            let h = ARENA_HALF;
            c.fill_rect([-h, -h], [h, h], colour::FLOOR);
            for k in [-0.5f32, 0.0, 0.5] {
                c.line(
                    [k * h * 2.0, -h],
                    [k * h * 2.0, h],
                    0.004,
                    colour::WALL,
                    0.15,
                );
                c.line(
                    [-h, k * h * 2.0],
                    [h, k * h * 2.0],
                    0.004,
                    colour::WALL,
                    0.15,
                );
            }
            for (a, b) in [
                ([-h, -h], [h, -h]),
                ([h, -h], [h, h]),
                ([h, h], [-h, h]),
                ([-h, h], [-h, -h]),
            ] {
                c.line(a, b, 0.015, colour::WALL, 1.0);
            }
        }
    }

    /// World (x, y) → pixel centre (column, row).
    fn to_px(&self, p: [f32; 2]) -> (f32, f32) {
        (self.cx + p[0] * self.scale, self.cy - p[1] * self.scale)
    }

    /// A filled axis-aligned rectangle between two world corners.
    pub(crate) fn fill_rect(&mut self, lo: [f32; 2], hi: [f32; 2], c: [u8; 3]) {
        let (x0, y1) = self.to_px(lo);
        let (x1, y0) = self.to_px(hi);
        for y in y0.floor().max(0.0) as i64..y1.ceil() as i64 {
            for x in x0.floor().max(0.0) as i64..x1.ceil() as i64 {
                self.frame.blend(x, y, c, 1.0);
            }
        }
    }

    /// An antialiased disc of world radius `r` (at least one pixel).
    pub(crate) fn disc(&mut self, p: [f32; 2], r: f32, c: [u8; 3], alpha: f32) {
        let (px, py) = self.to_px(p);
        let rp = (r * self.scale).max(1.0);
        self.shape(
            px,
            py,
            rp,
            c,
            |dx, dy| rp - (dx * dx + dy * dy).sqrt(),
            alpha,
        );
    }

    /// An antialiased ring (circle outline) of world radius `r`.
    pub(crate) fn ring(&mut self, p: [f32; 2], r: f32, width: f32, c: [u8; 3]) {
        let (px, py) = self.to_px(p);
        let rp = (r * self.scale).max(2.0);
        let half = (width * self.scale / 2.0).max(0.75);
        self.shape(
            px,
            py,
            rp + half,
            c,
            |dx, dy| half - ((dx * dx + dy * dy).sqrt() - rp).abs(),
            1.0,
        );
    }

    /// An antialiased stroke from `a` to `b` of world width `width`.
    pub(crate) fn line(&mut self, a: [f32; 2], b: [f32; 2], width: f32, c: [u8; 3], alpha: f32) {
        let (ax, ay) = self.to_px(a);
        let (bx, by) = self.to_px(b);
        let half = (width * self.scale / 2.0).max(0.6);
        let (x0, x1) = (ax.min(bx) - half - 1.0, ax.max(bx) + half + 1.0);
        let (y0, y1) = (ay.min(by) - half - 1.0, ay.max(by) + half + 1.0);
        let (dx, dy) = (bx - ax, by - ay);
        let len2 = (dx * dx + dy * dy).max(1e-12);
        for y in y0.floor() as i64..=y1.ceil() as i64 {
            for x in x0.floor() as i64..=x1.ceil() as i64 {
                let (qx, qy) = (x as f32 + 0.5 - ax, y as f32 + 0.5 - ay);
                let t = ((qx * dx + qy * dy) / len2).clamp(0.0, 1.0);
                let (ex, ey) = (qx - t * dx, qy - t * dy);
                let cover = (half - (ex * ex + ey * ey).sqrt() + 0.5).clamp(0.0, 1.0);
                if cover > 0.0 {
                    self.frame.blend(x, y, c, cover * alpha);
                }
            }
        }
    }

    /// A trail: segments whose opacity fades from the newest to the oldest.
    pub(crate) fn trail(&mut self, points: &VecDeque<[f32; 2]>, width: f32, c: [u8; 3]) {
        let n = points.len();
        for (i, (a, b)) in points.iter().zip(points.iter().skip(1)).enumerate() {
            let age = (i + 1) as f32 / n.max(2) as f32;
            self.line(*a, *b, width, c, 0.15 + 0.6 * age);
        }
    }

    /// Pixels within `reach` of (px, py) get `c` with the coverage that
    /// `inside(dx, dy)` (signed distance in pixels, > 0 inside) gives.
    fn shape(
        &mut self,
        px: f32,
        py: f32,
        reach: f32,
        c: [u8; 3],
        inside: impl Fn(f32, f32) -> f32,
        alpha: f32,
    ) {
        for y in (py - reach - 1.0).floor() as i64..=(py + reach + 1.0).ceil() as i64 {
            for x in (px - reach - 1.0).floor() as i64..=(px + reach + 1.0).ceil() as i64 {
                let cover =
                    (inside(x as f32 + 0.5 - px, y as f32 + 0.5 - py) + 0.5).clamp(0.0, 1.0);
                if cover > 0.0 {
                    self.frame.blend(x, y, c, cover * alpha);
                }
            }
        }
    }
}

/// The radius goals are drawn with (the success radius would be invisible).
pub(crate) const GOAL_RADIUS: f32 = 0.05;
/// The radius the agent is drawn with (its physical 0.02 m is 3 pixels).
pub(crate) const AGENT_DRAWN_RADIUS: f32 = 0.035;

/// A point task's picture: the arena, its goals (`(position, posed)`), the
/// trails, then the bodies (`(position, drawn radius, colour)`) on top.
pub(crate) fn point_scene(
    spec: &RenderSpec,
    goals: &[([f32; 2], bool)],
    trail: &Trail,
    bodies: &[([f32; 2], f32, [u8; 3])],
) -> Frame {
    let mut c = Canvas::new(spec, ARENA_HALF);
    Canvas::arena()(&mut c);
    for (g, posed) in goals {
        let col = if *posed { colour::POSED } else { colour::OTHER };
        c.disc(*g, GOAL_RADIUS, col, if *posed { 0.35 } else { 0.5 });
        c.ring(*g, GOAL_RADIUS, 0.01, col);
        if *posed {
            c.ring(*g, GOAL_RADIUS * 1.8, 0.008, col);
        }
    }
    for (k, (_, _, col)) in bodies.iter().enumerate() {
        if let Some(t) = trail.of(k) {
            c.trail(t, 0.012, *col);
        }
    }
    for (p, r, col) in bodies {
        c.disc(*p, *r, *col, 1.0);
    }
    c.frame
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_disc_lands_where_the_world_point_is() {
        let spec = RenderSpec::new(100, 100);
        let mut c = Canvas::new(&spec, 1.0);
        c.disc([0.5, 0.5], 0.1, [255, 0, 0], 1.0);
        // (0.5, 0.5) is right of and above the centre: column > 50, row < 50.
        let (px, py) = c.to_px([0.5, 0.5]);
        assert!(px > 70.0 && py < 30.0);
        assert_eq!(c.frame.pixel(px as u32, py as u32), [255, 0, 0]);
        assert_eq!(c.frame.pixel(50, 50), colour::OUTSIDE);
    }

    #[test]
    fn trails_keep_the_last_positions_only() {
        let mut t = Trail::default();
        t.restart(&[[0.0, 0.0]]);
        for i in 0..(TRAIL_LEN + 10) {
            t.push(&[[i as f32, 0.0]]);
        }
        let body = t.of(0).unwrap();
        assert_eq!(body.len(), TRAIL_LEN);
        assert_eq!(body.back(), Some(&[(TRAIL_LEN + 9) as f32, 0.0]));
        t.restart(&[[1.0, 1.0]]);
        assert_eq!(t.of(0).unwrap().len(), 1);
    }
}
