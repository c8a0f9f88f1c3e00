//! Pose2Sim's camera calibration, `Calib.toml` (OpenCV's model): one table a camera with
//! `name`, `size = [width, height]` (px), `matrix` (the 3×3 intrinsic matrix, px),
//! `distortions = [k1, k2, p1, p2]` (or with k3 as a fifth), `rotation` (the Rodrigues vector of
//! the world-to-camera rotation), `translation` (world-to-camera, m) and `fisheye`; a
//! `[metadata]` table is ignored. Cameras keep the file's order.

use crate::{Camera, VisionError};
use body::quote::excerpt;
use nalgebra::{Rotation3, Vector3};
use std::path::Path;

/// One camera's table.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraTable {
    name: String,
    size: [f64; 2],
    matrix: [[f64; 3]; 3],
    distortions: Vec<f64>,
    rotation: [f64; 3],
    translation: [f64; 3],
    #[serde(default)]
    fisheye: bool,
}

/// Reads a Pose2Sim `Calib.toml`.
pub fn load_pose2sim_toml(path: &Path) -> Result<Vec<Camera>, VisionError> {
    let text = body::bounds::read_text(path).map_err(|e| VisionError::io(path, e))?;
    let tables: toml::Table = text.parse().map_err(|e: toml::de::Error| VisionError::format(path, e.message().to_string()))?;
    let mut cameras = Vec::new();
    for (key, value) in tables.into_iter().filter(|(key, _)| key != "metadata") {
        let field = |message: String| VisionError::format(path, format!("[{}]: {message}", excerpt(&key)));
        let table: CameraTable = serde_path_to_error::deserialize(value)
            .map_err(|e| match e.path().to_string().as_str() {
                "." => field(e.inner().message().to_string()),
                path => field(format!("field `{}`: {}", excerpt(path), e.inner().message())),
            })?;
        cameras.push(camera_from_table(table).map_err(field)?);
    }
    if cameras.is_empty() {
        return Err(VisionError::format(path, "no camera table (`[cam_01]` with name, size, matrix, …)"));
    }
    crate::check_unique_names(&cameras).map_err(|e| VisionError::format(path, e))?;
    Ok(cameras)
}

fn camera_from_table(table: CameraTable) -> Result<Camera, String> {
    if table.fisheye {
        return Err("fisheye cameras are not supported".into());
    }
    let whole = |v: f64| (v >= 1.0 && v <= u32::MAX as f64 && v.fract() == 0.0).then_some(v as u32);
    let (Some(width), Some(height)) = (whole(table.size[0]), whole(table.size[1])) else {
        return Err(format!("`size` = {:?} is not a whole number of pixels", table.size));
    };
    if !matches!(table.distortions.len(), 4 | 5) {
        return Err(format!("`distortions` has {} values, expected 4 (k1, k2, p1, p2) or 5 (… k3)", table.distortions.len()));
    }
    let mut dist = [0.0; 5];
    dist[..table.distortions.len()].copy_from_slice(&table.distortions);
    let k = table.matrix;
    if k[1][0] != 0.0 || k[2] != [0.0, 0.0, 1.0] {
        return Err("`matrix` must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]]".into());
    }
    let camera = Camera {
        name: table.name,
        width,
        height,
        fx: k[0][0],
        fy: k[1][1],
        cx: k[0][2],
        cy: k[1][2],
        skew: if k[0][0] != 0.0 { k[0][1] / k[0][0] } else { 0.0 },
        dist,
        rotation: *Rotation3::new(Vector3::from(table.rotation)).matrix(),
        translation: Vector3::from(table.translation),
    };
    camera.validate()?;
    Ok(camera)
}

/// Cameras as a Pose2Sim `Calib.toml` (tables `cam_01`, `cam_02`, …).
pub fn cameras_to_pose2sim_toml(cameras: &[Camera]) -> String {
    let mut tables = toml::Table::new();
    for (i, c) in cameras.iter().enumerate() {
        let rotation = Rotation3::from_matrix_unchecked(c.rotation).scaled_axis();
        let [k1, k2, p1, p2, k3] = c.dist;
        let table = CameraTable {
            name: c.name.clone(),
            size: [c.width as f64, c.height as f64],
            matrix: [[c.fx, c.skew * c.fx, c.cx], [0.0, c.fy, c.cy], [0.0, 0.0, 1.0]],
            distortions: if k3 == 0.0 { vec![k1, k2, p1, p2] } else { vec![k1, k2, p1, p2, k3] },
            rotation: [rotation.x, rotation.y, rotation.z],
            translation: [c.translation.x, c.translation.y, c.translation.z],
            fisheye: false,
        };
        tables.insert(format!("cam_{:02}", i + 1), toml::Value::try_from(table).expect("a camera table is TOML"));
    }
    toml::to_string(&tables).expect("tables of numbers and strings are TOML")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_toml_reads_back_the_same_cameras() {
        let camera = Camera {
            name: "cam01".into(),
            width: 1088,
            height: 1920,
            fx: 1681.2,
            fy: 1681.0,
            cx: 533.0,
            cy: 948.1,
            skew: 0.0,
            dist: [-0.0007, 0.002, 1e-5, 1e-5, 0.0],
            rotation: *Rotation3::from_euler_angles(2.0, -0.4, 0.9).matrix(),
            translation: Vector3::new(0.3, 1.1, 3.2),
        };
        let dir = std::env::temp_dir().join(format!("dynatrack-toml-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("Calib.toml");
        std::fs::write(&path, cameras_to_pose2sim_toml(std::slice::from_ref(&camera))).unwrap();
        let back = load_pose2sim_toml(&path).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(back.len(), 1);
        assert_eq!((back[0].name.as_str(), back[0].width, back[0].height), ("cam01", 1088, 1920));
        assert!((back[0].rotation - camera.rotation).abs().max() < 1e-12);
        assert!((back[0].translation - camera.translation).norm() < 1e-12);
        assert_eq!(back[0].dist, camera.dist);
    }
}
