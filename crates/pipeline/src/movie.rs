//! A run's saved frames as an animation of `w − ⟨w⟩`
//! and the director side by side, time-stamped — the way
//! the paper shows its dynamic states in supplementary movies. MP4 (H.264)
//! through `ffmpeg` when it is on the `PATH`, else an animated PNG written
//! here with the `png` crate, which every browser plays. The colour ranges
//! are fixed over the whole movie, so a growing pattern is seen to grow.

use anyhow::{bail, Context as _, Result};
use figures::colormap::{cyclic_half_turn, diverging};
use figures::movie::{render_rgb, FieldPanel, MovieFrame};
use model::Field;
use results::simulation::Run;
use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};
use store::ResultReader;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Mp4,
    Apng,
}

/// MP4 when `ffmpeg` runs, else APNG.
pub fn available_format() -> Format {
    let ok = Command::new("ffmpeg")
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if ok {
        Format::Mp4
    } else {
        Format::Apng
    }
}

impl Format {
    pub fn extension(self) -> &'static str {
        match self {
            Format::Mp4 => "mp4",
            Format::Apng => "apng",
        }
    }
}

/// What the frames say besides the fields.
pub struct MovieText {
    pub title: String,
    pub notes: Vec<String>,
    /// Provenance for the container's metadata.
    pub comment: String,
}

/// `37 500`: thousands separated by a thin space.
fn grouped(t: f64) -> String {
    let s = format!("{}", t.round() as i64);
    let mut out = String::new();
    for (k, c) in s.chars().enumerate() {
        if k > 0 && (s.len() - k) % 3 == 0 && c != '-' {
            out.push('\u{2009}');
        }
        out.push(c);
    }
    out
}

/// The run's frames, drawn one at a time (a paper-grid movie does not fit
/// in memory at once).
struct Source<'a> {
    run: Run<'a>,
    text: &'a MovieText,
    times: Vec<f64>,
    nz: usize,
    ns: usize,
    z_extent: f64,
    time_scale: f64,
    /// max |w − ⟨w⟩| over all frames: the fixed colour range.
    amp: f64,
}

fn centred(w: Vec<f64>) -> Vec<f64> {
    let mean = w.iter().sum::<f64>() / w.len() as f64;
    w.into_iter().map(|v| v - mean).collect()
}

impl<'a> Source<'a> {
    fn open(res: &'a ResultReader, text: &'a MovieText) -> Result<Source<'a>> {
        let run = Run::open(res)?;
        let times = run.times().to_vec();
        let (g, m) = (run.grid(), run.attrs.model);
        let mut amp: f64 = 0.0;
        for k in 0..times.len() {
            amp = centred(run.frame(Field::W, k as isize)?)
                .iter()
                .fold(amp, |a, v| a.max(v.abs()));
        }
        Ok(Source {
            run,
            text,
            nz: g.nz,
            ns: g.ns,
            z_extent: g.lz / m.R,
            time_scale: m.A * m.Gamma,
            amp: if amp > 0.0 { amp } else { 1.0 },
            times,
        })
    }

    fn frame(&self, k: usize) -> Result<MovieFrame> {
        let (run, amp) = (&self.run, self.amp);
        let w = centred(run.frame(Field::W, k as isize)?);
        let (q1, q2) = (run.frame(Field::Q1, k as isize)?, run.frame(Field::Q2, k as isize)?);
        let psi: Vec<f64> = q1.iter().zip(&q2).map(|(a, b)| 0.5 * b.atan2(*a)).collect();
        let panel = |title: &str, values, map, range, ticks, label: &str, glyphs| FieldPanel {
            title: title.into(),
            nz: self.nz,
            ns: self.ns,
            z_extent: self.z_extent,
            s_extent: 2.0 * std::f64::consts::PI,
            values,
            map,
            range,
            ticks,
            colour_label: label.into(),
            glyphs,
        };
        Ok(MovieFrame {
            title: format!(
                "{} — tAΓ = {}",
                self.text.title,
                grouped(self.times[k] * self.time_scale)
            ),
            notes: self.text.notes.clone(),
            // Side by side (a long cylinder) needs the room.
            width: if self.z_extent < 0.6 * 2.0 * std::f64::consts::PI {
                1280
            } else {
                1800
            },
            panels: vec![
                panel(
                    "deformation w − ⟨w⟩ (inward +)",
                    w,
                    (|x| diverging(2.0 * x - 1.0)) as fn(f64) -> _,
                    (-amp, amp),
                    figures::style::nice_ticks(-amp, amp),
                    "w − ⟨w⟩",
                    None,
                ),
                panel(
                    "director ψ (colour) and its direction (segments)",
                    psi.iter().map(|a| a.to_degrees()).collect(),
                    |x| cyclic_half_turn(std::f64::consts::PI * (x - 0.5)),
                    (-90.0, 90.0),
                    vec![-90.0, -45.0, 0.0, 45.0, 90.0],
                    "ψ (degrees)",
                    Some((psi, (self.nz.max(self.ns) / 28).max(1))),
                ),
            ],
        })
    }
}

/// Writes the movie of the run file `res` to `out` (atomically: a
/// temporary name, then rename); returns the number of frames.
pub fn write(
    res: &ResultReader,
    text: &MovieText,
    out: &Path,
    format: Format,
    fps: u32,
    control: &crate::Control,
) -> Result<usize> {
    let src = Source::open(res, text)?;
    let n = src.times.len();
    if n == 0 {
        bail!("{}: no saved frames", res.path().display());
    }
    let partial = durable::Partial::beside(out)?;
    let tmp = partial.path().to_path_buf();
    let pb = control.display.count(n as u64, "movie frames");
    let draw = |k: usize| {
        control.check()?;
        render_rgb(&src.frame(k)?).map_err(|e| anyhow::anyhow!("drawing frame {k} of the movie: {e}"))
    };
    match format {
        Format::Mp4 => {
            let (w, h, _) = draw(0)?;
            let mut child = Command::new("ffmpeg")
                .args(["-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24"])
                .args(["-s", &format!("{w}x{h}"), "-r", &fps.to_string(), "-i", "-"])
                .args([
                    "-c:v",
                    "libx264",
                    "-pix_fmt",
                    "yuv420p",
                    "-crf",
                    "20",
                    "-movflags",
                    "+faststart",
                ])
                .args(["-metadata", &format!("title={}", text.title)])
                .args(["-metadata", &format!("comment={}", text.comment)])
                // The container is named, not guessed from the temporary's name.
                .args(["-f", "mp4"])
                .arg(&tmp)
                .stdin(Stdio::piped())
                .spawn()
                .context("starting ffmpeg")?;
            let fed = (|| -> Result<()> {
                let mut stdin = child.stdin.take().context("ffmpeg's stdin")?;
                for k in 0..n {
                    let (fw, fh, rgb) = draw(k)?;
                    anyhow::ensure!((fw, fh) == (w, h), "movie frames change size");
                    stdin.write_all(&rgb).context("writing to ffmpeg")?;
                    pb.inc(1);
                }
                Ok(())
            })();
            if let Err(e) = fed {
                // ffmpeg is stopped before its temporary goes: left running,
                // it would write (and with +faststart, re-create) it after.
                let _ = child.kill();
                let _ = child.wait();
                return Err(e);
            }
            let status = child.wait().context("waiting for ffmpeg")?;
            if !status.success() {
                let _ = std::fs::remove_file(&tmp);
                bail!("ffmpeg failed ({status}) writing {}", out.display());
            }
        }
        Format::Apng => {
            let (w, h, first) = draw(0)?;
            let file = std::fs::File::create(&tmp).with_context(|| tmp.display().to_string())?;
            let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            enc.set_animated(n as u32, 0)?;
            enc.set_frame_delay(1, fps.max(1) as u16)?;
            enc.add_itxt_chunk("Title".into(), text.title.clone())?;
            enc.add_itxt_chunk("Comment".into(), text.comment.clone())?;
            let mut writer = enc.write_header()?;
            writer.write_image_data(&first)?;
            pb.inc(1);
            for k in 1..n {
                let (fw, fh, rgb) = draw(k)?;
                anyhow::ensure!((fw, fh) == (w, h), "movie frames change size");
                writer.write_image_data(&rgb)?;
                pb.inc(1);
            }
            writer.finish()?;
        }
    }
    pb.finish();
    control.check()?;
    partial.commit()?;
    Ok(n)
}

#[cfg(test)]
mod tests {
    #[test]
    fn times_are_grouped_by_thousands() {
        assert_eq!(super::grouped(37_500.0), "37\u{2009}500");
        assert_eq!(super::grouped(150_000.0), "150\u{2009}000");
        assert_eq!(super::grouped(950.0), "950");
    }
}
