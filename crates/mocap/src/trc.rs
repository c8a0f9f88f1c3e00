//! OpenSim's marker files (`.trc`, PathFileType 4): written from marker tracks.
//!
//! Layout: the `PathFileType 4 (X/Y/Z) FILE` line; the `DataRate CameraRate NumFrames NumMarkers
//! Units OrigDataRate OrigDataStartFrame OrigNumFrames` names and their values; the
//! `Frame# Time name…` row (each name followed by two empty cells) and the `X1 Y1 Z1 X2 …` row;
//! then one row per frame (frames numbered from 1, time in seconds), all tab-separated. A marker
//! not seen in a frame has empty cells.
//!
//! Axes: OpenSim's world is y up, so a figure point `(x, y, z)` (x forward, y left, z up) is
//! written as `(x, z, −y)`: X forward, Y up, Z to the figure's right. Lengths in millimetres.

use crate::source::UpAxis;
use crate::Tracks;
use std::fmt::Write;

/// Millimetres per metre: TRC files are written in mm.
const MM_PER_M: f64 = 1000.0;

/// Marker tracks as TRC text, naming `file_name` in the first line; the data rate is the
/// tracks' median frame rate.
pub fn write_trc(tracks: &Tracks, file_name: &str) -> String {
    let names = tracks.names();
    let rate = tracks.fps();
    let frames = tracks.frames.len();
    let mut text = format!("PathFileType\t4\t(X/Y/Z)\t{file_name}\n");
    text.push_str("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n");
    let _ = writeln!(text, "{rate:.6}\t{rate:.6}\t{frames}\t{}\tmm\t{rate:.6}\t1\t{frames}", names.len());
    text.push_str("Frame#\tTime");
    for name in &names {
        let _ = write!(text, "\t{name}\t\t");
    }
    text.push_str("\n\t");
    for k in 1..=names.len() {
        let _ = write!(text, "\tX{k}\tY{k}\tZ{k}");
    }
    text.push_str("\n\n");
    for (f, (frame, t)) in tracks.frames.iter().zip(&tracks.times_s).enumerate() {
        let _ = write!(text, "{}\t{t:.6}", f + 1);
        for point in frame {
            match point {
                Some(p) => {
                    let p = UpAxis::Y.from_z_up(*p) * MM_PER_M;
                    let _ = write!(text, "\t{:.4}\t{:.4}\t{:.4}", p.x, p.y, p.z);
                }
                None => text.push_str("\t\t\t"),
            }
        }
        text.push('\n');
    }
    text
}
