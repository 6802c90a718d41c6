//! The video flags `imitate` and `rollout` share (issue 30): `--video`,
//! `--video-format`, `--strip`, `--frame-size`. Where each file goes is
//! decided, and its directory checked writable, before any work is done, so
//! a bad path fails at once and writes nothing.

use anyhow::Context as _;
use onedemo_core::render::RenderSpec;
use onedemo_train::video::{self, Recording, VideoFormat};
use std::path::{Path, PathBuf};

/// A video's container, as a flag.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// MP4 (H.264) when ffmpeg is installed, else GIF.
    Auto,
    /// Animated GIF (pure Rust, no ffmpeg needed).
    Gif,
    /// MP4 through ffmpeg (apt-get install ffmpeg).
    Mp4,
}

/// The video flags.
#[derive(clap::Args, Debug, Clone)]
pub struct VideoArgs {
    /// Write a video of the episode(s): to PATH if given (its extension .mp4 or .gif picks
    /// the format), else NAME.mp4/.gif in --out (or the current directory).
    #[arg(long, value_name = "PATH", num_args = 0..=1, default_missing_value = "")]
    pub video: Option<String>,
    /// The video's format when --video names no extension: auto = MP4 if ffmpeg is on
    /// PATH, else GIF.
    #[arg(long, value_enum, default_value = "auto")]
    pub video_format: Format,
    /// Write a film strip of N evenly spaced frames per episode (one row each) as
    /// NAME_strip.png beside the video (or in --out, or the current directory).
    #[arg(long, value_name = "N")]
    pub strip: Option<usize>,
    /// Each panel's size in pixels, WIDTHxHEIGHT (16 to 4096 per side).
    #[arg(long, value_name = "WxH", default_value = "320x240", value_parser = parse_size)]
    pub frame_size: (u32, u32),
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{s}` is not WIDTHxHEIGHT (e.g. 320x240)"))?;
    let side = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{s}` is not WIDTHxHEIGHT (e.g. 320x240)"))
    };
    let size = (side(w)?, side(h)?);
    RenderSpec::new(size.0, size.1)
        .check()
        .map_err(|e| e.to_string())?;
    Ok(size)
}

/// Where the outputs go, decided before any work.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The video's path (with its extension) and format.
    pub video: Option<(PathBuf, VideoFormat)>,
    /// The strip's path and frame count.
    pub strip: Option<(PathBuf, usize)>,
    /// The panel size.
    pub size: RenderSpec,
}

impl VideoArgs {
    /// Whether any picture was asked for.
    pub fn wanted(&self) -> bool {
        self.video.is_some() || self.strip.is_some()
    }

    /// The file names `name.{mp4,gif}` and `name_strip.png` that an output
    /// directory may hold.
    pub fn file_names(name: &str) -> [String; 3] {
        [
            format!("{name}.mp4"),
            format!("{name}.gif"),
            format!("{name}_strip.png"),
        ]
    }

    /// The paths, checked: `dir` is where files go without a PATH; `name`
    /// their stem. `dir` need not exist yet if `will_create` (it is --out).
    pub fn plan(&self, dir: &Path, name: &str, will_create: bool) -> anyhow::Result<Option<Plan>> {
        if !self.wanted() {
            return Ok(None);
        }
        let format = match self.video_format {
            Format::Auto => VideoFormat::Auto,
            Format::Gif => VideoFormat::Gif,
            Format::Mp4 => VideoFormat::Mp4,
        };
        let video = match &self.video {
            None => None,
            Some(p) if p.is_empty() => {
                let f = format.resolve();
                Some((dir.join(format!("{name}.{}", f.extension())), f))
            }
            Some(p) => {
                let p = Path::new(p);
                let by_ext = match p.extension().and_then(|e| e.to_str()) {
                    Some("mp4") => Some(VideoFormat::Mp4),
                    Some("gif") => Some(VideoFormat::Gif),
                    Some(other) => anyhow::bail!(
                        "--video {}: the extension .{other} is neither .mp4 nor .gif",
                        p.display()
                    ),
                    None => None,
                };
                let f = match (by_ext, self.video_format) {
                    (Some(f), Format::Auto) => f,
                    (Some(f), asked) if (f == VideoFormat::Mp4) != (asked == Format::Mp4) => {
                        anyhow::bail!(
                            "--video {} is a .{} file but --video-format is {asked:?}",
                            p.display(),
                            f.extension()
                        )
                    }
                    (Some(f), _) => f,
                    (None, _) => format.resolve(),
                };
                Some((p.with_extension(f.extension()), f))
            }
        };
        if let Some((_, VideoFormat::Mp4)) = &video {
            anyhow::ensure!(
                video::ffmpeg_available(),
                "--video: MP4 needs ffmpeg on PATH (apt-get install ffmpeg); use --video-format gif"
            );
        }
        let strip = match self.strip {
            None => None,
            Some(n) => {
                super::check_count("--strip", n, 64)?;
                let at = match &video {
                    Some((p, _)) => {
                        let stem = p.file_stem().unwrap_or_default().to_string_lossy();
                        p.with_file_name(format!("{stem}_strip.png"))
                    }
                    None => dir.join(format!("{name}_strip.png")),
                };
                Some((at, n))
            }
        };
        for p in video
            .iter()
            .map(|(p, _)| p)
            .chain(strip.iter().map(|(p, _)| p))
        {
            let parent = match p.parent() {
                Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                _ => PathBuf::from("."),
            };
            if will_create && parent == dir && !dir.exists() {
                continue;
            }
            check_writable(&parent).with_context(|| format!("cannot write {}", p.display()))?;
            anyhow::ensure!(!p.is_dir(), "{} is a directory", p.display());
        }
        Ok(Some(Plan {
            video,
            strip,
            size: RenderSpec::new(self.frame_size.0, self.frame_size.1),
        }))
    }
}

/// Errors unless `dir` is a directory this process can create files in
/// (a probe file, removed at once).
fn check_writable(dir: &Path) -> anyhow::Result<()> {
    anyhow::ensure!(dir.is_dir(), "{} is not a directory", dir.display());
    let probe = dir.join(format!(".onedemo-write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").with_context(|| format!("{} is not writable", dir.display()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

impl Plan {
    /// Writes the planned video (the recordings side by side at real-time
    /// speed for control period `dt`) and strip; returns what was written.
    pub fn write(
        &self,
        recordings: &[&Recording],
        dt: f64,
        stride: usize,
    ) -> anyhow::Result<Vec<PathBuf>> {
        let mut written = vec![];
        if let Some((path, format)) = &self.video {
            let frames = video::side_by_side(recordings)?;
            let stem = path.with_extension("");
            let p = video::write_video(&stem, &frames, video::fps_for(dt, stride), *format)?;
            written.push(p);
        }
        if let Some((path, n)) = &self.strip {
            let strip = video::film_strip(recordings, *n)?;
            video::write_png(path, &strip)?;
            written.push(path.clone());
        }
        Ok(written)
    }
}
