//! Pictures of an env's state (issue 30): what [`crate::env::Env::render`]
//! returns, how it is asked for, and why it can fail.
//!
//! A [`Frame`] is plain RGB8, rows top to bottom — what Gymnasium's
//! `render_mode = "rgb_array"` returns (an `H × W × 3` uint8 array), so
//! frames go to video encoders, film strips and numpy unchanged. Rendering is
//! optional: an env that cannot draw itself answers
//! [`RenderError::Unsupported`], never a blank picture.
//!
//! ```
//! use onedemo_core::render::{Frame, RenderSpec};
//!
//! let spec = RenderSpec::new(64, 48);
//! let mut a = Frame::filled(spec.width, spec.height, [255, 255, 255]);
//! a.put(3, 4, [255, 0, 0]);
//! let b = Frame::filled(64, 48, [0, 0, 0]);
//! let both = Frame::side_by_side(&[a, b], [128, 128, 128])?;
//! // Side by side with a 4-pixel gutter between them.
//! assert_eq!((both.width, both.height), (64 + Frame::GUTTER + 64, 48));
//! assert_eq!(both.pixel(3, 4), [255, 0, 0]);
//! # Ok::<(), onedemo_core::render::RenderError>(())
//! ```

/// Which view of the scene to draw.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Camera {
    /// The env's own choice: the whole arena from above for the point tasks,
    /// a camera that tracks the body for Hopper, the workspace for Sawyer.
    #[default]
    Default,
    /// A camera the env's model declares by name (MuJoCo's `<camera name=…>`).
    Named(String),
}

/// The size and view of a frame to render.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RenderSpec {
    /// Width in pixels, in [`RenderSpec::MIN_SIDE`, `RenderSpec::MAX_SIDE`].
    pub width: u32,
    /// Height in pixels, same range.
    pub height: u32,
    /// The view.
    pub camera: Camera,
}

impl RenderSpec {
    /// The smallest side a frame may have.
    pub const MIN_SIDE: u32 = 16;
    /// The largest side (MuJoCo's offscreen buffer and a film strip of 16
    /// frames stay well inside memory at this size).
    pub const MAX_SIDE: u32 = 4096;

    /// A frame of `width × height` from the default camera.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            camera: Camera::Default,
        }
    }

    /// Errors unless both sides are in range: an env calls this first.
    pub fn check(&self) -> Result<(), RenderError> {
        let ok = |s: u32| (Self::MIN_SIDE..=Self::MAX_SIDE).contains(&s);
        if ok(self.width) && ok(self.height) {
            Ok(())
        } else {
            Err(RenderError::BadSize {
                width: self.width,
                height: self.height,
            })
        }
    }
}

impl Default for RenderSpec {
    /// 320 × 240, the default camera.
    fn default() -> Self {
        Self::new(320, 240)
    }
}

/// Why a frame could not be rendered. The env's state is unchanged.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RenderError {
    /// The env has no renderer.
    #[error("env `{env}` cannot render")]
    Unsupported {
        /// Env id.
        env: String,
    },
    /// A side is outside [16, 4096] pixels.
    #[error(
        "a frame of {width}×{height} pixels: each side must be in [{}, {}]",
        RenderSpec::MIN_SIDE,
        RenderSpec::MAX_SIDE
    )]
    BadSize {
        /// Asked width.
        width: u32,
        /// Asked height.
        height: u32,
    },
    /// `render` before the first `reset`: there is no state to draw.
    #[error("env `{env}`: render before reset (there is no state to draw)")]
    NotReset {
        /// Env id.
        env: String,
    },
    /// A named camera the env's model does not have.
    #[error("env `{env}` has no camera `{camera}` (cameras: {known})")]
    UnknownCamera {
        /// Env id.
        env: String,
        /// The name asked for.
        camera: String,
        /// The names it has, comma-separated (`default` first).
        known: String,
    },
    /// The renderer itself failed (e.g. no OpenGL context could be made).
    #[error("env `{env}`: rendering failed: {what}")]
    Backend {
        /// Env id.
        env: String,
        /// What failed, with the fix where one is known.
        what: String,
    },
    /// Frames of different sizes were to be joined.
    #[error("frames of different sizes cannot be joined ({a_w}×{a_h} and {b_w}×{b_h})")]
    SizeMismatch {
        /// First frame's width.
        a_w: u32,
        /// First frame's height.
        a_h: u32,
        /// The other's width.
        b_w: u32,
        /// The other's height.
        b_h: u32,
    },
}

/// An RGB8 picture, rows top to bottom, 3 bytes per pixel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width · height · 3` bytes.
    pub rgb: Vec<u8>,
}

impl Frame {
    /// A frame of one colour.
    pub fn filled(width: u32, height: u32, colour: [u8; 3]) -> Self {
        let n = width as usize * height as usize;
        let mut rgb = Vec::with_capacity(n * 3);
        for _ in 0..n {
            rgb.extend_from_slice(&colour);
        }
        Self { width, height, rgb }
    }

    /// The pixel at column `x`, row `y` (panics outside, like slice indexing).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = self.index(x, y);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// Sets a pixel; outside the frame it does nothing (drawing clips).
    pub fn put(&mut self, x: u32, y: u32, colour: [u8; 3]) {
        if x < self.width && y < self.height {
            let i = self.index(x, y);
            self.rgb[i..i + 3].copy_from_slice(&colour);
        }
    }

    /// Blends `colour` over the pixel with opacity `alpha` ∈ [0, 1];
    /// outside the frame it does nothing.
    pub fn blend(&mut self, x: i64, y: i64, colour: [u8; 3], alpha: f32) {
        if x < 0 || y < 0 || x >= i64::from(self.width) || y >= i64::from(self.height) {
            return;
        }
        let a = alpha.clamp(0.0, 1.0);
        let i = self.index(x as u32, y as u32);
        for k in 0..3 {
            let old = f32::from(self.rgb[i + k]);
            self.rgb[i + k] = (old + (f32::from(colour[k]) - old) * a).round() as u8;
        }
    }

    /// Whether any pixel of the rectangle `[x0, x1) × [y0, y1)` differs
    /// between two frames of the same size (tests: "the hand moved → the
    /// pixels in the hand's region differ").
    pub fn region_differs(&self, other: &Frame, x0: u32, y0: u32, x1: u32, y1: u32) -> bool {
        if (self.width, self.height) != (other.width, other.height) {
            return true;
        }
        (y0..y1.min(self.height))
            .any(|y| (x0..x1.min(self.width)).any(|x| self.pixel(x, y) != other.pixel(x, y)))
    }

    /// Frames of one height joined left to right with a 4-pixel gutter of
    /// `gutter` between them.
    pub fn side_by_side(frames: &[Frame], gutter: [u8; 3]) -> Result<Frame, RenderError> {
        Self::join(frames, gutter, true)
    }

    /// Frames of one width joined top to bottom with a 4-pixel gutter.
    pub fn stacked(frames: &[Frame], gutter: [u8; 3]) -> Result<Frame, RenderError> {
        Self::join(frames, gutter, false)
    }

    /// The gutter between joined frames, in pixels.
    pub const GUTTER: u32 = 4;

    fn join(frames: &[Frame], gutter: [u8; 3], across: bool) -> Result<Frame, RenderError> {
        let Some(first) = frames.first() else {
            return Ok(Frame::filled(0, 0, gutter));
        };
        for f in frames {
            let same = if across {
                f.height == first.height
            } else {
                f.width == first.width
            };
            if !same {
                return Err(RenderError::SizeMismatch {
                    a_w: first.width,
                    a_h: first.height,
                    b_w: f.width,
                    b_h: f.height,
                });
            }
        }
        let n = frames.len() as u32;
        let gaps = Self::GUTTER * (n - 1);
        let (w, h) = if across {
            (
                frames.iter().map(|f| f.width).sum::<u32>() + gaps,
                first.height,
            )
        } else {
            (
                first.width,
                frames.iter().map(|f| f.height).sum::<u32>() + gaps,
            )
        };
        let mut out = Frame::filled(w, h, gutter);
        let mut offset = 0u32;
        for f in frames {
            for y in 0..f.height {
                for x in 0..f.width {
                    let (ox, oy) = if across {
                        (x + offset, y)
                    } else {
                        (x, y + offset)
                    };
                    out.put(ox, oy, f.pixel(x, y));
                }
            }
            offset += if across { f.width } else { f.height } + Self::GUTTER;
        }
        Ok(out)
    }

    fn index(&self, x: u32, y: u32) -> usize {
        assert!(
            x < self.width && y < self.height,
            "pixel ({x}, {y}) outside a {}×{} frame",
            self.width,
            self.height
        );
        (y as usize * self.width as usize + x as usize) * 3
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_outside_the_range_are_refused() {
        assert!(RenderSpec::new(16, 4096).check().is_ok());
        for (w, h) in [(15, 100), (100, 0), (4097, 64)] {
            assert_eq!(
                RenderSpec::new(w, h).check(),
                Err(RenderError::BadSize {
                    width: w,
                    height: h
                })
            );
        }
    }

    #[test]
    fn joining_places_each_frame_and_refuses_mismatched_sizes() {
        let a = Frame::filled(2, 3, [1, 1, 1]);
        let b = Frame::filled(5, 3, [9, 9, 9]);
        let j = Frame::side_by_side(&[a.clone(), b.clone()], [0, 0, 0]).unwrap();
        assert_eq!((j.width, j.height), (2 + 4 + 5, 3));
        assert_eq!(j.pixel(1, 2), [1, 1, 1]);
        assert_eq!(j.pixel(3, 0), [0, 0, 0]);
        assert_eq!(j.pixel(6, 1), [9, 9, 9]);
        assert!(matches!(
            Frame::stacked(&[a, b], [0, 0, 0]),
            Err(RenderError::SizeMismatch { .. })
        ));
    }

    /// An env that does not implement `render` answers the typed error.
    #[test]
    fn an_env_without_a_renderer_says_so() {
        use crate::env::{Backend, Env, EnvError, EnvSpec, Metric, StepOutcome};
        use crate::task::Task;
        struct Blind(EnvSpec);
        impl Env for Blind {
            fn spec(&self) -> &EnvSpec {
                &self.0
            }
            fn reset(&mut self, _: u64, _: Option<Task>) -> Result<Vec<f32>, EnvError> {
                Ok(vec![0.0])
            }
            fn task(&self) -> Task {
                Task::Empty
            }
            fn step(&mut self, _: &[f32]) -> Result<StepOutcome, EnvError> {
                Err(self.0.not_reset())
            }
        }
        let env = Blind(EnvSpec {
            id: "blind".into(),
            version: 1,
            backend: Backend::Analytic,
            obs_dim: 1,
            act_dim: 1,
            horizon: 1,
            dt: 0.1,
            metric: Metric::FinalReward,
            num_tasks: 1,
            obs_low: vec![0.0],
            obs_high: vec![1.0],
            goal_space: vec![],
            goal_low: vec![],
            goal_high: vec![],
            forward_velocity: None,
            goal_reference: vec![],
            task_entries: vec![],
        });
        assert_eq!(
            env.render(&RenderSpec::default()),
            Err(RenderError::Unsupported {
                env: "blind".into()
            })
        );
        assert_eq!(
            RenderError::Unsupported {
                env: "blind".into()
            }
            .to_string(),
            "env `blind` cannot render"
        );
    }

    #[test]
    fn blending_mixes_and_clips() {
        let mut f = Frame::filled(2, 2, [0, 0, 0]);
        f.blend(0, 0, [200, 100, 0], 0.5);
        f.blend(-1, 5, [255, 255, 255], 1.0);
        assert_eq!(f.pixel(0, 0), [100, 50, 0]);
        assert_eq!(f.pixel(1, 1), [0, 0, 0]);
        let g = Frame::filled(2, 2, [0, 0, 0]);
        assert!(f.region_differs(&g, 0, 0, 1, 1));
        assert!(!f.region_differs(&g, 1, 0, 2, 2));
    }
}
