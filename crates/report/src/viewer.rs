//! The 3D view of a report: the markers of the estimate (and of the ground truth beside it, when
//! there is one) as stick figures playing over time, over the scene's ground grid and boxes.
//! Self-contained: the data is embedded as JSON and drawn by `viewer.js` on a canvas, with no
//! network and no library.

use body::markers::{marker_index, LIMBS};
use body::{Figure, Q};
use physics::Scene;

/// One stick figure of the view.
pub struct ViewedTrack<'a> {
    /// Its name, shown in the view.
    pub name: &'a str,
    /// Its colour, `#rrggbb`.
    pub colour: &'a str,
    /// Its figure.
    pub figure: &'a Figure,
    /// One pose per frame.
    pub poses: &'a [Q],
}

/// The embedded data: frame times, bones as marker index pairs, every track's marker positions
/// per frame (mm, rounded), and the scene.
#[derive(serde::Serialize)]
struct ViewerData<'a> {
    times_s: &'a [f64],
    bones: Vec<[usize; 2]>,
    tracks: Vec<TrackData<'a>>,
    scene: &'a Scene,
}

#[derive(serde::Serialize)]
struct TrackData<'a> {
    name: &'a str,
    colour: &'a str,
    /// Per frame, every marker's x, y, z in turn, mm.
    frames: Vec<Vec<i32>>,
}

/// The view's HTML: a canvas, play/pause, a frame slider, the data and the script.
pub fn motion_viewer(times_s: &[f64], tracks: &[ViewedTrack], scene: &Scene) -> Result<String, serde_json::Error> {
    let bones = LIMBS.iter().filter_map(|(a, b)| Some([marker_index(a)?, marker_index(b)?])).collect();
    let tracks = tracks
        .iter()
        .map(|t| TrackData {
            name: t.name,
            colour: t.colour,
            frames: t.poses.iter().map(|q| t.figure.marker_positions(q).iter().flat_map(|p| p.iter().map(|v| (1000.0 * v).round() as i32)).collect()).collect(),
        })
        .collect();
    // `</` cannot end the script element early in JSON written as `<\/`.
    let data = serde_json::to_string(&ViewerData { times_s, bones, tracks, scene })?.replace("</", "<\\/");
    Ok(format!(
        "<div class=\"viewer\"><canvas id=\"viewer-canvas\" width=\"720\" height=\"420\"></canvas><br>\n<button id=\"viewer-play\" type=\"button\">pause</button> <input id=\"viewer-frame\" type=\"range\" min=\"0\" value=\"0\" step=\"1\" style=\"width:480px\"> <span id=\"viewer-time\"></span> <small>(drag to turn the view; grid lines 1 m apart)</small></div>\n<script type=\"application/json\" id=\"viewer-data\">{data}</script>\n<script>\n{}</script>\n",
        include_str!("viewer.js")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bone_joins_two_markers_and_the_data_is_embedded() {
        assert!(LIMBS.iter().all(|(a, b)| marker_index(a).is_some() && marker_index(b).is_some()));
        let figure = Figure::default();
        let poses = vec![[0.0; body::DOF_COUNT]; 2];
        let html = motion_viewer(&[0.0, 0.1], &[ViewedTrack { name: "estimate", colour: "#d62728", figure: &figure, poses: &poses }], &Scene::flat()).unwrap();
        assert!(html.contains("<canvas id=\"viewer-canvas\""));
        let json = html.split("id=\"viewer-data\">").nth(1).unwrap().split("</script>").next().unwrap();
        let value: serde_json::Value = serde_json::from_str(json).unwrap();
        assert_eq!(value["bones"].as_array().unwrap().len(), LIMBS.len());
        assert_eq!(value["tracks"][0]["frames"][1].as_array().unwrap().len(), 3 * figure.markers().len());
        assert!(!html.contains("http"), "no network");
    }
}
