//! `biped run --video FILE.gif`: the walk as an animated GIF for papers and slides, drawn from
//! the core's geometry (the joints of `Model::points`, the terrain's `height`, the contact
//! forces of each sample) with plotters into a bitmap, then written frame by frame with the
//! pure-Rust `gif` encoder, so nothing but this binary is needed and a long walk never sits in
//! memory.
//!
//! Every pixel is mapped to a fixed 256-colour palette (a 6×6×6 colour cube and 40 greys)
//! instead of a per-frame quantiser: the drawing uses few colours, the mapping is one division
//! per channel, and the same walk gives the same bytes.

use crate::figures::{register_font, FONT};
use biped_core::model::{Model, Side};
use biped_core::sample::Sample;
use biped_core::terrain::Terrain;
use biped_core::walk::WalkSetup;
use plotters::prelude::*;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Frame size, pixels (16:9).
const W: u32 = 640;
const H: u32 = 360;
/// Pixels per metre: the frame shows 3.2 m × 1.8 m around the walker.
const SCALE: f64 = 200.0;
/// The camera looks this far below the hip, m (the ground sits near the bottom).
const CAMERA_BELOW_HIP: f64 = 0.35;
/// Length of a contact-force arrow per newton, m/N (the walker's weight, 460 N, is 0.23 m).
const ARROW_PER_N: f64 = 5e-4;
/// Most frames per second (GIF delays are whole centiseconds, and viewers slow delays under
/// 2 cs down).
pub const MAX_FPS: u32 = 50;

const RIGHT: RGBColor = RGBColor(31, 90, 200);
const LEFT: RGBColor = RGBColor(230, 120, 20);
const TORSO: RGBColor = RGBColor(60, 60, 60);
const GROUND: RGBColor = RGBColor(205, 205, 205);
const FORCE: RGBColor = RGBColor(0, 160, 60);
const PUSH: RGBColor = RGBColor(220, 0, 0);

/// Records a walk into a GIF, one frame every `every` control samples.
pub struct Recorder {
    encoder: gif::Encoder<BufWriter<File>>,
    path: PathBuf,
    model: Model,
    terrain: Terrain,
    control_dt: f64,
    every: u64,
    delay_cs: u16,
    frames: usize,
    title: String,
    rgb: Vec<u8>,
    indices: Vec<u8>,
}

/// The fixed palette: 216 colours of a 6×6×6 cube, then 40 greys.
fn palette() -> Vec<u8> {
    let mut p = Vec::with_capacity(256 * 3);
    for r in 0..6u32 {
        for g in 0..6u32 {
            for b in 0..6u32 {
                p.extend([r * 51, g * 51, b * 51].map(|c| c as u8));
            }
        }
    }
    for k in 0..40u32 {
        let v = (k * 255 / 39) as u8;
        p.extend([v, v, v]);
    }
    p
}

/// The palette index nearest to one pixel (greys to the grey ramp, so text stays smooth).
fn index_of(r: u8, g: u8, b: u8) -> u8 {
    let level = |c: u8| (c as u32 * 5 + 127) / 255;
    if r == g && g == b {
        216 + ((r as u32 * 39 + 127) / 255) as u8
    } else {
        (level(r) * 36 + level(g) * 6 + level(b)) as u8
    }
}

/// Why the video was not made.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    /// A frame rate outside 1 … [`MAX_FPS`].
    #[error("--fps: {0} is not 1 to {MAX_FPS} frames per second")]
    Fps(u32),
    /// The walker's body does not make a model.
    #[error("--video: {0}")]
    Model(#[from] biped_core::Error),
    /// The file could not be created or written.
    #[error("--video: cannot write {}: {source}", path.display())]
    Write {
        /// The GIF.
        path: std::path::PathBuf,
        /// The system's reason.
        source: std::io::Error,
    },
    /// The GIF encoder refused (its message).
    #[error("--video: writing {}: {message}", path.display())]
    Encode {
        /// The GIF.
        path: std::path::PathBuf,
        /// The encoder's message.
        message: String,
    },
    /// A frame could not be drawn (plotters' message).
    #[error("--video: drawing a frame: {0}")]
    Draw(String),
}

impl Recorder {
    /// Starts `path` for the walk of `setup` at `fps` frames per second of simulated time.
    pub fn new(
        path: &Path,
        setup: &WalkSetup,
        fps: u32,
        title: String,
    ) -> Result<Self, VideoError> {
        if fps == 0 || fps > MAX_FPS {
            return Err(VideoError::Fps(fps));
        }
        let model = Model::new(setup.body)?;
        let control_dt = setup.control.control_dt;
        let every = ((1.0 / (fps as f64 * control_dt)).round() as u64).max(1);
        let delay_cs = ((100.0 * every as f64 * control_dt).round() as u16).max(1);
        let file = File::create(path).map_err(|e| VideoError::Write {
            path: path.to_path_buf(),
            source: e,
        })?;
        let encode = |e: gif::EncodingError| VideoError::Encode {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let mut encoder = gif::Encoder::new(BufWriter::new(file), W as u16, H as u16, &palette())
            .map_err(encode)?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(encode)?;
        register_font();
        Ok(Self {
            encoder,
            path: path.to_path_buf(),
            model,
            terrain: setup.terrain,
            control_dt,
            every,
            delay_cs,
            frames: 0,
            title,
            rgb: vec![255; (W * H * 3) as usize],
            indices: vec![0; (W * H) as usize],
        })
    }

    /// Control samples between frames.
    pub fn every(&self) -> u64 {
        self.every
    }

    /// Hands the recorder a sample of the walk (every sample, in order); it draws a frame at
    /// every `every`-th.
    pub fn sample(&mut self, s: &Sample) -> Result<(), VideoError> {
        let k = (s.time / self.control_dt).round() as u64;
        if k % self.every != 0 {
            return Ok(());
        }
        self.draw(s).map_err(|e| VideoError::Draw(e.to_string()))?;
        for (i, px) in self.rgb.chunks_exact(3).enumerate() {
            self.indices[i] = index_of(px[0], px[1], px[2]);
        }
        let frame = gif::Frame {
            delay: self.delay_cs,
            width: W as u16,
            height: H as u16,
            buffer: std::borrow::Cow::Borrowed(&self.indices),
            ..gif::Frame::default()
        };
        self.encoder
            .write_frame(&frame)
            .map_err(|e| VideoError::Encode {
                path: self.path.clone(),
                message: e.to_string(),
            })?;
        self.frames += 1;
        Ok(())
    }

    /// Closes the file; returns the number of frames written.
    pub fn finish(self) -> Result<usize, VideoError> {
        let path = self.path.clone();
        let write = |e: std::io::Error| VideoError::Write {
            path: path.clone(),
            source: e,
        };
        let w = self.encoder.into_inner().map_err(|e| VideoError::Encode {
            path: path.clone(),
            message: e.to_string(),
        })?;
        w.into_inner().map_err(|e| write(e.into_error()))?;
        Ok(self.frames)
    }

    /// Draws one frame of sample `s` into the bitmap.
    fn draw(&mut self, s: &Sample) -> Result<(), Box<dyn std::error::Error>> {
        let pts = self.model.points(&s.q);
        let (cx, cy) = (s.hip_world[0], s.hip_world[1] - CAMERA_BELOW_HIP);
        let px = |p: [f64; 2]| -> (i32, i32) {
            (
                (W as f64 / 2.0 + (p[0] - cx) * SCALE).round() as i32,
                (H as f64 / 2.0 - (p[1] - cy) * SCALE).round() as i32,
            )
        };
        let terrain = self.terrain;
        let root = BitMapBackend::with_buffer(&mut self.rgb, (W, H)).into_drawing_area();
        root.fill(&WHITE)?;
        // The ground: the profile sampled every 5 mm across the frame, filled below.
        let half = W as f64 / 2.0 / SCALE + 0.05;
        let n = (2.0 * half / 0.005) as usize;
        let mut ground: Vec<(i32, i32)> = (0..=n)
            .map(|i| {
                let x = cx - half + i as f64 * 0.005;
                px([x, terrain.height(x)])
            })
            .collect();
        ground.push((W as i32 + 10, H as i32 + 10));
        ground.push((-10, H as i32 + 10));
        root.draw(&Polygon::new(ground.clone(), GROUND.filled()))?;
        ground.truncate(n + 1);
        root.draw(&PathElement::new(ground, BLACK.stroke_width(2)))?;
        // Marks every half metre, so the motion reads against the ground.
        let first = ((cx - half) / 0.5).ceil() as i64;
        for m in first..=((cx + half) / 0.5).floor() as i64 {
            let x = m as f64 * 0.5;
            let (a, b) = (
                px([x, terrain.height(x)]),
                px([x, terrain.height(x) - 0.05]),
            );
            root.draw(&PathElement::new(vec![a, b], BLACK.stroke_width(1)))?;
        }
        let (st, sw) = match s.support {
            Side::Right => (RIGHT, LEFT),
            Side::Left => (LEFT, RIGHT),
        };
        // The swing leg behind, the torso, the support leg in front.
        let legs = [
            (vec![pts.hip, pts.knee_sw, pts.foot_sw], sw),
            (vec![pts.hip, pts.torso_top], TORSO),
            (vec![pts.foot_st, pts.knee_st, pts.hip], st),
        ];
        for (chain, colour) in &legs {
            let line: Vec<(i32, i32)> = chain.iter().map(|p| px(*p)).collect();
            let width = if *colour == TORSO { 9 } else { 6 };
            root.draw(&PathElement::new(line.clone(), colour.stroke_width(width)))?;
            for p in line {
                root.draw(&Circle::new(p, 4, BLACK.filled()))?;
            }
        }
        root.draw(&Circle::new(px(pts.torso_com), 6, WHITE.filled()))?;
        for (foot, f) in [(pts.foot_st, s.f_st), (pts.foot_sw, s.f_sw)] {
            arrow(
                &root,
                px(foot),
                px([foot[0] + f[0] * ARROW_PER_N, foot[1] + f[1] * ARROW_PER_N]),
                FORCE,
            )?;
        }
        if s.f_ext != [0.0; 2] {
            let c = pts.torso_com;
            let tail = [c[0] - s.f_ext[0] * 2e-3, c[1] - s.f_ext[1] * 2e-3];
            arrow(&root, px(tail), px(c), PUSH)?;
        }
        let speed = s.hip_vel[0];
        root.draw(&Text::new(
            format!("t = {:.2} s   hip speed {speed:.2} m/s", s.time),
            (12, 10),
            (FONT, 18).into_font().color(&BLACK),
        ))?;
        root.draw(&Text::new(
            self.title.clone(),
            (12, 34),
            (FONT, 14).into_font().color(&RGBColor(90, 90, 90)),
        ))?;
        root.present()?;
        Ok(())
    }
}

/// An arrow from `a` to `b` (pixels), none when they coincide.
fn arrow<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    a: (i32, i32),
    b: (i32, i32),
    c: RGBColor,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
    let len = (dx * dx + dy * dy).sqrt();
    if len < 2.0 {
        return Ok(());
    }
    let (ux, uy) = (dx / len, dy / len);
    let head = 8.0_f64.min(len);
    let side = |sgn: f64| {
        (
            (b.0 as f64 - head * ux + sgn * 0.5 * head * uy).round() as i32,
            (b.1 as f64 - head * uy - sgn * 0.5 * head * ux).round() as i32,
        )
    };
    root.draw(&PathElement::new(vec![a, b], c.stroke_width(3)))?;
    root.draw(&Polygon::new(vec![b, side(1.0), side(-1.0)], c.filled()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_palette_holds_what_the_drawing_uses() {
        let p = palette();
        assert_eq!(p.len(), 256 * 3);
        for c in [WHITE, BLACK, GROUND, RGBColor(51, 102, 204)] {
            let i = index_of(c.0, c.1, c.2) as usize;
            let got = [p[3 * i], p[3 * i + 1], p[3 * i + 2]];
            for (g, w) in got.iter().zip([c.0, c.1, c.2]) {
                assert!((*g as i32 - w as i32).abs() <= 26, "{c:?} -> {got:?}");
            }
        }
    }
}
