//! Frames of a recording, in order: a video file decoded by an `ffmpeg` program (frames piped as
//! PPM images, so each carries its own size), or a folder of JPEG/PNG/BMP images taken in name
//! order.
//!
//! The `ffmpeg` used is `$DYNATRACK_FFMPEG`, else the project's (`third_party/ffmpeg/ffmpeg`,
//! installed by `scripts/install-ffmpeg.sh`), else the system's on PATH.

use crate::VisionError;
use image::RgbImage;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdout, Command, Stdio};

/// The `ffmpeg` program to run.
pub fn ffmpeg_program() -> PathBuf {
    if let Some(path) = std::env::var_os("DYNATRACK_FFMPEG") {
        return PathBuf::from(path);
    }
    let project = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../third_party/ffmpeg/ffmpeg");
    if project.exists() {
        project
    } else {
        PathBuf::from("ffmpeg")
    }
}

/// Where frames come from.
enum Frames {
    Video { child: Child, stdout: BufReader<ChildStdout> },
    Folder { files: Vec<PathBuf>, next: usize },
}

/// A recording's frames, read one at a time.
pub struct FrameSource {
    path: PathBuf,
    frames: Frames,
    /// Frames read so far.
    read: usize,
    /// The video's frame rate as its container states it, frames/s (None for image folders).
    pub rate: Option<f64>,
}

impl FrameSource {
    /// Opens a video file or a folder of images.
    pub fn open(path: &Path) -> Result<FrameSource, VisionError> {
        let metadata = std::fs::metadata(path).map_err(|e| VisionError::io(path, e))?;
        if metadata.is_dir() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(path)
                .map_err(|e| VisionError::io(path, e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| matches!(p.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref(), Some("jpg" | "jpeg" | "png" | "bmp")))
                .collect();
            files.sort();
            if files.is_empty() {
                return Err(VisionError::io(path, "no JPEG, PNG or BMP frames in the folder"));
            }
            return Ok(FrameSource { path: path.to_path_buf(), frames: Frames::Folder { files, next: 0 }, read: 0, rate: None });
        }
        if !metadata.is_file() {
            return Err(VisionError::io(path, "not a regular file or a folder"));
        }
        let program = ffmpeg_program();
        let rate = video_rate(&program, path)?;
        let mut child = Command::new(&program)
            .args(["-nostdin", "-v", "error", "-i"])
            .arg(path)
            .args(["-f", "image2pipe", "-vcodec", "ppm", "-"])
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| VisionError::io(&program, format!("cannot run ffmpeg ({e}): run `bash scripts/install-ffmpeg.sh` or set DYNATRACK_FFMPEG")))?;
        let stdout = BufReader::with_capacity(1 << 22, child.stdout.take().expect("piped"));
        Ok(FrameSource { path: path.to_path_buf(), frames: Frames::Video { child, stdout }, read: 0, rate })
    }

    /// The next frame, or None after the last.
    pub fn next_frame(&mut self) -> Result<Option<RgbImage>, VisionError> {
        let frame = match &mut self.frames {
            Frames::Folder { files, next } => match files.get(*next) {
                Some(file) => {
                    *next += 1;
                    Some(crate::load_rgb(file)?)
                }
                None => None,
            },
            Frames::Video { child, stdout } => match read_ppm(stdout).map_err(|e| VisionError::format(&self.path, format!("frame {}: {e}", self.read)))? {
                Some(image) => Some(image),
                None => {
                    let (succeeded, stderr) = finish(child);
                    if !succeeded {
                        let message = stderr.lines().last().unwrap_or("ffmpeg failed").trim().to_string();
                        return Err(VisionError::format(&self.path, format!("cannot decode the video: {}", body::quote::excerpt(&message))));
                    }
                    None
                }
            },
        };
        if frame.is_some() {
            self.read += 1;
        }
        Ok(frame)
    }
}

impl Drop for FrameSource {
    fn drop(&mut self) {
        if let Frames::Video { child, .. } = &mut self.frames {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// Waits for a child whose stdout was read to its end: whether it succeeded, and its stderr.
fn finish(child: &mut Child) -> (bool, String) {
    let mut stderr = String::new();
    if let Some(mut pipe) = child.stderr.take() {
        let _ = pipe.read_to_string(&mut stderr);
    }
    (child.wait().map(|s| s.success()).unwrap_or(false), stderr)
}

/// The frame rate a video's container states (`ffmpeg -i` prints `…, 60 fps, …`), frames/s;
/// an error when ffmpeg cannot read the file.
fn video_rate(program: &Path, path: &Path) -> Result<Option<f64>, VisionError> {
    let output = Command::new(program)
        .args(["-nostdin", "-hide_banner", "-i"])
        .arg(path)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| VisionError::io(program, format!("cannot run ffmpeg ({e}): run `bash scripts/install-ffmpeg.sh` or set DYNATRACK_FFMPEG")))?;
    let text = String::from_utf8_lossy(&output.stderr);
    let Some(stream) = text.lines().find(|l| l.contains("Stream") && l.contains("Video:")) else {
        let reason = text.lines().last().unwrap_or("no video stream").trim().to_string();
        return Err(VisionError::format(path, format!("not a readable video: {}", body::quote::excerpt(&reason))));
    };
    Ok(stream.split(',').find_map(|part| part.trim().strip_suffix(" fps").and_then(|v| v.trim().parse::<f64>().ok())).filter(|r| *r > 0.0))
}

/// One binary PPM (`P6`, 8-bit) from the pipe, or None at its end.
fn read_ppm(reader: &mut impl BufRead) -> Result<Option<RgbImage>, String> {
    if reader.fill_buf().map_err(|e| e.to_string())?.is_empty() {
        return Ok(None);
    }
    let mut fields = Vec::new();
    while fields.len() < 4 {
        let mut word = Vec::new();
        loop {
            let mut byte = [0u8];
            reader.read_exact(&mut byte).map_err(|e| format!("PPM header: {e}"))?;
            if byte[0].is_ascii_whitespace() {
                if !word.is_empty() {
                    break;
                }
            } else {
                word.push(byte[0]);
            }
        }
        fields.push(String::from_utf8_lossy(&word).into_owned());
    }
    let number = |s: &str| s.parse::<u32>().map_err(|_| format!("PPM header field `{}`", body::quote::excerpt(s)));
    if fields[0] != "P6" || number(&fields[3])? != 255 {
        return Err("not an 8-bit binary PPM frame".into());
    }
    let (width, height) = (number(&fields[1])?, number(&fields[2])?);
    body::bounds::image_size("video frame", width, height).map_err(|e| e.to_string())?;
    let mut pixels = vec![0u8; width as usize * height as usize * 3];
    reader.read_exact(&mut pixels).map_err(|e| format!("truncated frame: {e}"))?;
    Ok(RgbImage::from_raw(width, height, pixels))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ppm_frames_are_read_in_turn() {
        let mut bytes = b"P6\n2 1\n255\n".to_vec();
        bytes.extend([1, 2, 3, 4, 5, 6]);
        bytes.extend(b"P6 1 1 255\n");
        bytes.extend([7, 8, 9]);
        let mut reader = BufReader::new(&bytes[..]);
        let first = read_ppm(&mut reader).unwrap().unwrap();
        assert_eq!((first.width(), first.get_pixel(1, 0).0), (2, [4, 5, 6]));
        assert_eq!(read_ppm(&mut reader).unwrap().unwrap().get_pixel(0, 0).0, [7, 8, 9]);
        assert!(read_ppm(&mut reader).unwrap().is_none());
        assert!(read_ppm(&mut BufReader::new(&b"P6\n2 1\n255\n\x01"[..])).unwrap_err().contains("truncated"));
    }
}
