//! Videos and film strips of episodes (issue 30): what the agent does, seen.
//!
//! An episode is recorded by rendering the env ([`Env::render`]) at every
//! `stride`-th step of the one rollout loop
//! ([`onedemo_core::rollout::rollout_observed`]). A demonstration file
//! stores observations, not simulator states, so it is *replayed*: reset with
//! its seed and task, its actions played back ([`ReplayPolicy`]), and each
//! replayed observation checked against the recorded one — a demo that does
//! not replay on this build (another backend, an older env version) is an
//! error, never a video of something else.
//!
//! Recordings become a side-by-side video ([`side_by_side`], the demo left
//! and the imitation right, each labelled with its step and metric), written
//! as MP4 through Debian's `ffmpeg` when it is installed or as a GIF by a
//! pure-Rust encoder otherwise ([`write_video`]), and a film strip
//! ([`film_strip`]: N evenly spaced frames per recording, one row each —
//! the paper's Fig. 1 layout) written as PNG.
//!
//! ```
//! use onedemo_core::policy::RandomPolicy;
//! use onedemo_core::render::RenderSpec;
//! use onedemo_core::seed::Seeds;
//! use onedemo_train::video::{film_strip, record_policy};
//!
//! let mut env = onedemo_envs::make("point-multi-goal", None)?;
//! let mut random = RandomPolicy::new(Seeds::new(0).rng("random"));
//! let size = RenderSpec::new(64, 48);
//! let (episode, recording) = record_policy(env.as_mut(), &mut random, 7, None, &size, 10, "random")?;
//! assert_eq!(recording.frames.len(), episode.trajectory.len() / 10 + 1);
//! let strip = film_strip(&[&recording], 4)?;
//! assert_eq!(strip.height, 48);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use onedemo_core::demo::Demonstration;
use onedemo_core::env::{Env, Metric};
use onedemo_core::policy::{Policy, ReplayPolicy};
use onedemo_core::render::{Frame, RenderError, RenderSpec};
use onedemo_core::rollout::{Episode, RolloutError, rollout_observed};
use onedemo_core::task::Task;
use std::path::{Path, PathBuf};

/// Why a video or strip could not be made.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    /// The env could not render (no renderer, no GL context, a bad size).
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The episode failed.
    #[error("recording an episode: {0}")]
    Rollout(#[from] RolloutError),
    /// A demonstration does not replay on this build.
    #[error(
        "the recorded episode (seed {seed}) does not replay on this build: at step {step} its observation differs from the replay's by {deviation:.3e}; it was recorded by `{created_by}` (a demo: re-record it with `onedemo demo`)"
    )]
    ReplayMismatch {
        /// The demo's reset seed.
        seed: u64,
        /// The first step that differs.
        step: usize,
        /// The largest entry difference there.
        deviation: f32,
        /// The demo's `created_by`.
        created_by: String,
    },
    /// A strip of no frames, or frames of no recording.
    #[error("{0}")]
    Empty(&'static str),
    /// The encoder failed.
    #[error("encoding {path}: {what}")]
    Encode {
        /// The file being written.
        path: PathBuf,
        /// What failed.
        what: String,
    },
    /// MP4 was asked for and `ffmpeg` is not installed.
    #[error("MP4 needs ffmpeg on PATH (apt-get install ffmpeg); or ask for a GIF")]
    NoFfmpeg,
    /// Writing the file failed.
    #[error("writing {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

/// One episode as pictures.
#[derive(Debug, Clone)]
pub struct Recording {
    /// What it shows (`demo`, `imitation`, `explorer`, …).
    pub label: String,
    /// The frames, at steps `steps[i]`.
    pub frames: Vec<Frame>,
    /// The step of each frame: 0, stride, 2·stride, …, and the last step.
    pub steps: Vec<usize>,
    /// The episode's length in steps.
    pub length: usize,
    /// The env's metric and its value on the episode.
    pub metric: Metric,
    /// The metric's value.
    pub score: f64,
}

/// The stride that plays an env of control period `dt` near real time at
/// ≤ 30 frames per second.
pub fn stride_for(dt: f64) -> usize {
    if dt.is_finite() && dt > 0.0 {
        (1.0 / (30.0 * dt)).ceil().max(1.0) as usize
    } else {
        1
    }
}

/// Frames per second for real-time playback of frames `stride` steps apart.
pub fn fps_for(dt: f64, stride: usize) -> f64 {
    if dt.is_finite() && dt > 0.0 {
        1.0 / (dt * stride.max(1) as f64)
    } else {
        25.0
    }
}

/// Rolls `policy` out (seed, task as [`onedemo_core::rollout::rollout`])
/// and renders every `stride`-th step and the last.
pub fn record_policy(
    env: &mut dyn Env,
    policy: &mut dyn Policy,
    seed: u64,
    task: Option<Task>,
    size: &RenderSpec,
    stride: usize,
    label: &str,
) -> Result<(Episode, Recording), VideoError> {
    size.check()?;
    let stride = stride.max(1);
    let mut frames = vec![];
    let mut steps = vec![];
    let mut failed: Option<RenderError> = None;
    let mut last_step = 0;
    // Only every `stride`-th step is drawn; the last step is drawn after the
    // rollout (the env stays in its final state), so an episode that ends off
    // the stride still shows its ending.
    let episode = rollout_observed(env, policy, seed, task, &mut |env, k| {
        last_step = k;
        if failed.is_some() || k % stride != 0 {
            return;
        }
        match env.render(size) {
            Ok(f) => {
                frames.push(f);
                steps.push(k);
            }
            Err(e) => failed = Some(e),
        }
    })?;
    if let Some(e) = failed {
        return Err(e.into());
    }
    if last_step % stride != 0 {
        frames.push(env.render(size)?);
        steps.push(last_step);
    }
    let metric = env.spec().metric;
    let recording = Recording {
        label: label.to_string(),
        frames,
        steps,
        length: episode.trajectory.len(),
        metric,
        score: episode.trajectory.score(metric),
    };
    Ok((episode, recording))
}

/// Replays `demo` in `env` (its seed, task and actions) and renders it,
/// checking each replayed observation against the demo's.
pub fn record_demo(
    env: &mut dyn Env,
    demo: &Demonstration,
    size: &RenderSpec,
    stride: usize,
) -> Result<Recording, VideoError> {
    let mut recording = record_replay(
        env,
        &demo.trajectory,
        demo.meta.seed,
        size,
        stride,
        "demo",
        &demo.meta.created_by,
    )?;
    recording.score = demo.meta.score;
    Ok(recording)
}

/// Replays a recorded trajectory in `env` (reset with `seed` and its task,
/// its actions played back) and renders it, checking each replayed
/// observation against the recorded one; `origin` names who recorded it,
/// for the mismatch error.
pub fn record_replay(
    env: &mut dyn Env,
    t: &onedemo_core::trajectory::Trajectory,
    seed: u64,
    size: &RenderSpec,
    stride: usize,
    label: &str,
    origin: &str,
) -> Result<Recording, VideoError> {
    let mut replay = ReplayPolicy::new(t.actions().to_vec(), t.act_dim());
    let (episode, recording) =
        record_policy(env, &mut replay, seed, Some(t.task()), size, stride, label)?;
    let mismatch = |step, deviation| VideoError::ReplayMismatch {
        seed,
        step,
        deviation,
        created_by: origin.to_string(),
    };
    let replayed = &episode.trajectory;
    for k in 0..=t.len().min(replayed.len()) {
        let d = t
            .obs(k)
            .iter()
            .zip(replayed.obs(k))
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        // A replay on the recording build matches bit for bit (envs are
        // deterministic in their seed); 1e-4 leaves room for rounding only.
        if d.is_nan() || d > 1e-4 {
            return Err(mismatch(k, d));
        }
    }
    if replayed.len() != t.len() {
        return Err(mismatch(t.len().min(replayed.len()), f32::INFINITY));
    }
    Ok(recording)
}

/// The recordings' frames side by side, one video frame per step of the
/// longest (a shorter recording holds its last frame), each panel labelled
/// with its name, step and metric.
pub fn side_by_side(recordings: &[&Recording]) -> Result<Vec<Frame>, VideoError> {
    let n = recordings
        .iter()
        .map(|r| r.frames.len())
        .max()
        .filter(|n| *n > 0)
        .ok_or(VideoError::Empty("no frames to make a video of"))?;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let panels: Vec<Frame> = recordings
            .iter()
            .map(|r| {
                let j = i.min(r.frames.len() - 1);
                let mut f = r.frames[j].clone();
                label(&mut f, &panel_text(r, j));
                f
            })
            .collect();
        out.push(Frame::side_by_side(&panels, GUTTER)?);
    }
    Ok(out)
}

/// `n` evenly spaced frames of each recording (first and last included),
/// one row per recording, each labelled with its step; recordings in the
/// order given (the paper's Fig. 1: demo on top, imitation below).
pub fn film_strip(recordings: &[&Recording], n: usize) -> Result<Frame, VideoError> {
    if n == 0 {
        return Err(VideoError::Empty("a film strip needs at least one frame"));
    }
    let mut rows = vec![];
    for r in recordings {
        if r.frames.is_empty() {
            return Err(VideoError::Empty("a recording without frames"));
        }
        let m = r.frames.len();
        let cells: Vec<Frame> = (0..n)
            .map(|i| {
                let j = if n == 1 { 0 } else { i * (m - 1) / (n - 1) };
                let mut f = r.frames[j].clone();
                let text = if i == 0 {
                    format!("{}  t={}", r.label, r.steps[j])
                } else if i + 1 == n {
                    format!("t={}  {} {:.3}", r.steps[j], r.metric.name(), r.score)
                } else {
                    format!("t={}", r.steps[j])
                };
                label(&mut f, &[text]);
                f
            })
            .collect();
        rows.push(Frame::side_by_side(&cells, GUTTER)?);
    }
    if rows.is_empty() {
        return Err(VideoError::Empty("no recordings for a film strip"));
    }
    Ok(Frame::stacked(&rows, GUTTER)?)
}

/// The gutter colour between panels.
const GUTTER: [u8; 3] = [40, 40, 40];

fn panel_text(r: &Recording, j: usize) -> Vec<String> {
    vec![
        format!("{}  step {}/{}", r.label, r.steps[j], r.length),
        format!("{} {:.3}", r.metric.name(), r.score),
    ]
}

/// Writes `lines` in the top-left corner on a translucent dark band.
pub fn label(frame: &mut Frame, lines: &[String]) {
    use plotters::prelude::*;
    crate::plot::register_font();
    let (w, h) = (frame.width, frame.height);
    let size = (f64::from(h) / 16.0).clamp(9.0, 18.0);
    let line_h = (size * 1.25) as i32;
    let band_w = lines
        .iter()
        .map(|l| (l.chars().count() as f64 * size * 0.56) as i32 + 8)
        .max()
        .unwrap_or(0)
        .min(w as i32);
    let band_h = line_h * lines.len() as i32 + 6;
    let root = BitMapBackend::with_buffer(&mut frame.rgb, (w, h)).into_drawing_area();
    // Drawing only fails on a buffer of the wrong size, which cannot be.
    let _ = root.draw(&Rectangle::new(
        [(0, 0), (band_w, band_h)],
        RGBAColor(0, 0, 0, 0.55).filled(),
    ));
    for (i, l) in lines.iter().enumerate() {
        let style = TextStyle::from((crate::plot::FONT, size).into_font()).color(&WHITE);
        let _ = root.draw(&Text::new(l.clone(), (4, 3 + line_h * i as i32), style));
    }
    let _ = root.present();
}

/// The container of a video.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VideoFormat {
    /// MP4 (H.264) when `ffmpeg` is installed, else GIF.
    Auto,
    /// An animated GIF (pure Rust; 256 colours per frame).
    Gif,
    /// MP4 (H.264, yuv420p) through `ffmpeg`.
    Mp4,
}

impl VideoFormat {
    /// The format `Auto` resolves to on this machine.
    pub fn resolve(self) -> Self {
        match self {
            VideoFormat::Auto if ffmpeg_available() => VideoFormat::Mp4,
            VideoFormat::Auto => VideoFormat::Gif,
            f => f,
        }
    }

    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self.resolve() {
            VideoFormat::Mp4 => "mp4",
            _ => "gif",
        }
    }
}

/// Whether `ffmpeg` runs on this machine.
pub fn ffmpeg_available() -> bool {
    std::process::Command::new("ffmpeg")
        .arg("-version")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Writes `frames` at `fps` as `stem.mp4` or `stem.gif` (per `format`),
/// atomically: a temporary file beside it, renamed into place. Returns the
/// path written.
pub fn write_video(
    stem: &Path,
    frames: &[Frame],
    fps: f64,
    format: VideoFormat,
) -> Result<PathBuf, VideoError> {
    let first = frames
        .first()
        .ok_or(VideoError::Empty("no frames to make a video of"))?;
    if let Some(f) = frames
        .iter()
        .find(|f| (f.width, f.height) != (first.width, first.height))
    {
        return Err(RenderError::SizeMismatch {
            a_w: first.width,
            a_h: first.height,
            b_w: f.width,
            b_h: f.height,
        }
        .into());
    }
    let format = format.resolve();
    let path = stem.with_extension(format.extension());
    if format == VideoFormat::Mp4 && !ffmpeg_available() {
        return Err(VideoError::NoFfmpeg);
    }
    let tmp = temp_path(&path);
    let io = |source| VideoError::Io {
        path: path.clone(),
        source,
    };
    let result = match format {
        VideoFormat::Mp4 => write_mp4(&tmp, frames, fps),
        _ => write_gif(&tmp, frames, fps),
    };
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(match e {
            VideoError::Encode { what, .. } => VideoError::Encode {
                path: path.clone(),
                what,
            },
            e => e,
        });
    }
    std::fs::rename(&tmp, &path).map_err(io)?;
    Ok(path)
}

fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

fn write_gif(path: &Path, frames: &[Frame], fps: f64) -> Result<(), VideoError> {
    let encode = |what: String| VideoError::Encode {
        path: path.to_path_buf(),
        what,
    };
    let (w, h) = (frames[0].width, frames[0].height);
    let (Ok(w16), Ok(h16)) = (u16::try_from(w), u16::try_from(h)) else {
        return Err(encode(format!("{w}×{h} is larger than GIF allows")));
    };
    let file = std::fs::File::create(path).map_err(|source| VideoError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut enc = gif::Encoder::new(std::io::BufWriter::new(file), w16, h16, &[])
        .map_err(|e| encode(e.to_string()))?;
    enc.set_repeat(gif::Repeat::Infinite)
        .map_err(|e| encode(e.to_string()))?;
    // GIF delays are in 1/100 s.
    let delay = (100.0 / fps.max(1.0)).round().clamp(2.0, 65535.0) as u16;
    for f in frames {
        let mut g = gif::Frame::from_rgb_speed(w16, h16, &f.rgb, 10);
        g.delay = delay;
        enc.write_frame(&g).map_err(|e| encode(e.to_string()))?;
    }
    drop(enc);
    Ok(())
}

fn write_mp4(path: &Path, frames: &[Frame], fps: f64) -> Result<(), VideoError> {
    use std::io::Write as _;
    let encode = |what: String| VideoError::Encode {
        path: path.to_path_buf(),
        what,
    };
    let (w, h) = (frames[0].width, frames[0].height);
    // yuv420p needs even sides: pad by one pixel where odd.
    let pad = "pad=ceil(iw/2)*2:ceil(ih/2)*2";
    let mut child = std::process::Command::new("ffmpeg")
        .args([
            "-loglevel",
            "error",
            "-y",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24",
        ])
        .args([
            "-s",
            &format!("{w}x{h}"),
            "-framerate",
            &format!("{fps:.4}"),
        ])
        .args([
            "-i", "pipe:0", "-vf", pad, "-c:v", "libx264", "-pix_fmt", "yuv420p",
        ])
        .args(["-crf", "18", "-an", "-f", "mp4"])
        .arg(path)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .map_err(|e| encode(format!("starting ffmpeg: {e}")))?;
    {
        let mut stdin = child
            .stdin
            .take()
            .ok_or_else(|| encode("no stdin".into()))?;
        for f in frames {
            if let Err(e) = stdin.write_all(&f.rgb) {
                // ffmpeg quit early; its stderr says why.
                drop(stdin);
                let out = child
                    .wait_with_output()
                    .map_err(|e| encode(e.to_string()))?;
                return Err(encode(format!(
                    "{e}: {}",
                    String::from_utf8_lossy(&out.stderr).trim()
                )));
            }
        }
    }
    let out = child
        .wait_with_output()
        .map_err(|e| encode(e.to_string()))?;
    if !out.status.success() {
        return Err(encode(format!(
            "ffmpeg failed: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    Ok(())
}

/// Reads a GIF written by [`write_video`] back into frames (RGB), and each
/// frame's delay in seconds: for checking a video, and for tools that want
/// the pixels without a decoder of their own.
pub fn read_gif(path: &Path) -> Result<(Vec<Frame>, Vec<f64>), VideoError> {
    let encode = |what: String| VideoError::Encode {
        path: path.to_path_buf(),
        what,
    };
    let file = std::fs::File::open(path).map_err(|source| VideoError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts
        .read_info(std::io::BufReader::new(file))
        .map_err(|e| encode(e.to_string()))?;
    let (w, h) = (u32::from(d.width()), u32::from(d.height()));
    let mut frames = vec![];
    let mut delays = vec![];
    while let Some(f) = d.read_next_frame().map_err(|e| encode(e.to_string()))? {
        // write_video writes whole frames at the origin.
        if (u32::from(f.width), u32::from(f.height), f.left, f.top) != (w, h, 0, 0) {
            return Err(encode("a partial frame (not written by onedemo)".into()));
        }
        let rgb = f
            .buffer
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        frames.push(Frame {
            width: w,
            height: h,
            rgb,
        });
        delays.push(f64::from(f.delay) / 100.0);
    }
    Ok((frames, delays))
}

/// The mean absolute difference per channel between two frames of one
/// size (0–255), over the rows `rows` (a video's lossy encoding is compared
/// to its frames with a tolerance); `None` for mismatched sizes or rows.
pub fn mean_abs_diff(a: &Frame, b: &Frame, rows: std::ops::Range<u32>) -> Option<f64> {
    if (a.width, a.height) != (b.width, b.height) || rows.end > a.height || rows.is_empty() {
        return None;
    }
    let row = a.width as usize * 3;
    let (lo, hi) = (rows.start as usize * row, rows.end as usize * row);
    let sum: f64 = a.rgb[lo..hi]
        .iter()
        .zip(&b.rgb[lo..hi])
        .map(|(x, y)| (f64::from(*x) - f64::from(*y)).abs())
        .sum();
    Some(sum / (hi - lo) as f64)
}

/// A frame as PNG bytes (RGB, 8 bits).
pub fn png_bytes(frame: &Frame) -> Result<Vec<u8>, VideoError> {
    let err = |e: png::EncodingError| VideoError::Encode {
        path: PathBuf::from("<png>"),
        what: e.to_string(),
    };
    let mut out = vec![];
    let mut enc = png::Encoder::new(&mut out, frame.width, frame.height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header().map_err(err)?;
    w.write_image_data(&frame.rgb).map_err(err)?;
    w.finish().map_err(err)?;
    Ok(out)
}

/// Writes a frame as a PNG file, atomically.
pub fn write_png(path: &Path, frame: &Frame) -> Result<(), VideoError> {
    let bytes = png_bytes(frame)?;
    onedemo_core::io::write_atomic(path, &bytes).map_err(|source| VideoError::Io {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use onedemo_core::policy::RandomPolicy;
    use onedemo_core::seed::Seeds;

    fn recording(label: &str, n: usize) -> Recording {
        Recording {
            label: label.into(),
            frames: (0..n)
                .map(|i| Frame::filled(160, 120, [i as u8 * 10, 0, 0]))
                .collect(),
            steps: (0..n).map(|i| i * 5).collect(),
            length: (n - 1) * 5,
            metric: Metric::FinalReward,
            score: 0.5,
        }
    }

    #[test]
    fn the_stride_plays_near_real_time() {
        assert_eq!(stride_for(0.01), 4); // 25 fps
        assert_eq!(stride_for(0.008), 5); // hopper: 25 fps
        assert_eq!(stride_for(0.05), 1);
        assert!((fps_for(0.01, 4) - 25.0).abs() < 1e-9);
        assert_eq!(stride_for(f64::NAN), 1);
    }

    #[test]
    fn a_shorter_recording_holds_its_last_frame() {
        let a = recording("demo", 5);
        let b = recording("imitation", 3);
        let frames = side_by_side(&[&a, &b]).unwrap();
        assert_eq!(frames.len(), 5);
        assert_eq!(frames[0].width, 160 * 2 + Frame::GUTTER);
        // The right panel's bottom-right pixel (outside the label) is b's
        // last frame from index 2 on.
        let px = |f: &Frame| f.pixel(f.width - 1, f.height - 1);
        assert_eq!(px(&frames[4]), [20, 0, 0]);
        assert_eq!(px(&frames[1]), [10, 0, 0]);
    }

    #[test]
    fn a_strip_takes_the_first_and_last_frames() {
        let a = recording("demo", 9);
        let s = film_strip(&[&a, &a], 3).unwrap();
        assert_eq!(s.width, 3 * 160 + 2 * Frame::GUTTER);
        assert_eq!(s.height, 2 * 120 + Frame::GUTTER);
        // The third cell's bottom-right corner: frame 8.
        assert_eq!(s.pixel(s.width - 1, 119), [80, 0, 0]);
        assert!(matches!(film_strip(&[&a], 0), Err(VideoError::Empty(_))));
    }

    #[test]
    fn a_demo_replays_and_a_tampered_one_is_refused() {
        let mut env = onedemo_envs::make("point-multi-goal", None).unwrap();
        let mut expert = onedemo_envs::expert("point-multi-goal").unwrap();
        let size = RenderSpec::new(32, 32);
        let (ep, _) = record_policy(env.as_mut(), &mut expert, 3, None, &size, 50, "x").unwrap();
        let spec = env.spec().clone();
        let demo = Demonstration {
            meta: onedemo_envs::demo_meta(&spec, "pd-to-goal", 3, 0.0, "test".into()),
            trajectory: ep.trajectory,
        };
        let rec = record_demo(env.as_mut(), &demo, &size, 50).unwrap();
        assert_eq!(rec.steps, vec![0, 50, 100, 150, 200]);
        let mut other = demo.clone();
        other.meta.seed = 4;
        assert!(matches!(
            record_demo(env.as_mut(), &other, &size, 50),
            Err(VideoError::ReplayMismatch { step: 0, .. })
        ));
    }

    #[test]
    fn an_ending_off_the_stride_is_drawn_once_and_as_the_env_ends() {
        let mut env = onedemo_envs::make("point-multi-goal", None).unwrap();
        let mut random = RandomPolicy::new(Seeds::new(2).rng("r"));
        let size = RenderSpec::new(40, 30);
        let (_, rec) = record_policy(env.as_mut(), &mut random, 1, None, &size, 60, "r").unwrap();
        // 200 steps, every 60th drawn, then the ending.
        assert_eq!(rec.steps, vec![0, 60, 120, 180, 200]);
        assert_eq!(rec.frames.len(), rec.steps.len());
        assert_eq!(rec.frames.last().unwrap(), &env.render(&size).unwrap());
        assert_ne!(
            rec.frames[3], rec.frames[4],
            "the last frame is the ending, not step 180"
        );
    }

    #[test]
    fn a_gif_decodes_to_the_frames_written() {
        let mut env = onedemo_envs::make("point-multi-goal", None).unwrap();
        let mut random = RandomPolicy::new(Seeds::new(1).rng("r"));
        let size = RenderSpec::new(48, 32);
        let (_, rec) = record_policy(env.as_mut(), &mut random, 0, None, &size, 40, "r").unwrap();
        let dir = std::env::temp_dir().join(format!("onedemo-video-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = write_video(&dir.join("v"), &rec.frames, 25.0, VideoFormat::Gif).unwrap();
        let (frames, delays) = read_gif(&path).unwrap();
        assert_eq!(frames.len(), rec.frames.len());
        for (n, (f, want)) in frames.iter().zip(&rec.frames).enumerate() {
            let err = mean_abs_diff(f, want, 0..want.height).unwrap();
            assert!(err < 3.0, "frame {n}: mean error {err}");
            assert!((delays[n] - 0.04).abs() < 1e-9);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
