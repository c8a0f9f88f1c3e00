//! Calibrated pinhole cameras with skew and Bouguet-style lens distortion, and their files: the
//! project's JSON, Bouguet `.cal` files and OpenCV-style YAML (`intri.yml`, `extri.yml`).
//!
//! Projection (Bouguet's toolbox, OpenCV's model): `p_cam = rotation · p_world + translation`,
//! `x = p_cam.x / p_cam.z`, `y = p_cam.y / p_cam.z`, `r² = x² + y²`, radial
//! `1 + k1 r² + k2 r⁴ + k3 r⁶`, tangential `(2 p1 x y + p2 (r² + 2x²), p1 (r² + 2y²) + 2 p2 x y)`,
//! then `u = fx (x_d + skew · y_d) + cx`, `v = fy y_d + cy`: `skew` is Bouguet's `alpha_c`, the
//! skew coefficient as a fraction of fx. Pixel centres are at whole coordinates.

use body::bounds;
use body::quote::excerpt;
use crate::VisionError;
use nalgebra::{Matrix3, Rotation3, Vector2, Vector3};
use std::path::Path;

/// A calibrated camera.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Name, e.g. `C1`.
    pub name: String,
    /// Image width, px.
    pub width: u32,
    /// Image height, px.
    pub height: u32,
    /// Focal length along x, px.
    pub fx: f64,
    /// Focal length along y, px.
    pub fy: f64,
    /// Principal point x, px.
    pub cx: f64,
    /// Principal point y, px.
    pub cy: f64,
    /// Skew coefficient (Bouguet's alpha_c).
    pub skew: f64,
    /// Distortion `[k1, k2, p1, p2, k3]`.
    pub dist: [f64; 5],
    /// Rotation `camera_from_world`.
    pub rotation: Matrix3<f64>,
    /// Translation `camera_from_world`, m.
    pub translation: Vector3<f64>,
}

/// Tolerance on RᵀR = I for a calibration's rotation.
const ORTHONORMAL_TOLERANCE: f64 = 1e-4;

impl Camera {
    /// Checks the calibration: a name, an image size within [`bounds::image_size`], positive
    /// focal lengths, values of magnitude at most [`bounds::MAX_COORDINATE`], an orthonormal
    /// right-handed rotation.
    pub fn validate(&self) -> Result<(), String> {
        let name = excerpt(&self.name);
        if self.name.trim().is_empty() {
            return Err("a camera has an empty name".into());
        }
        bounds::image_size(&format!("camera {name}: image size"), self.width, self.height).map_err(|e| e.to_string())?;
        let finite = [self.fx, self.fy, self.cx, self.cy, self.skew].iter().chain(&self.dist).chain(self.rotation.iter()).chain(self.translation.iter()).all(|v| v.abs() <= bounds::MAX_COORDINATE);
        if !finite || self.fx <= 0.0 || self.fy <= 0.0 {
            return Err(format!("camera {name}: focal lengths must be positive and every value a number of magnitude at most {}", bounds::MAX_COORDINATE));
        }
        let error = (self.rotation.transpose() * self.rotation - Matrix3::identity()).abs().max();
        if error > ORTHONORMAL_TOLERANCE || self.rotation.determinant() < 0.0 {
            return Err(format!("camera {name}: the rotation is not orthonormal (|RᵀR − I| = {error:.2e})"));
        }
        Ok(())
    }

    /// Position of the camera centre in the world, m.
    pub fn center(&self) -> Vector3<f64> {
        -(self.rotation.transpose() * self.translation)
    }

    /// A world point in camera coordinates, m.
    #[inline]
    pub fn to_camera(&self, point_world: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * point_world + self.translation
    }

    /// Pixel of a point in camera coordinates (in front of the camera).
    #[inline]
    pub fn project_camera_point(&self, p: &Vector3<f64>) -> Vector2<f64> {
        let (x, y) = (p.x / p.z, p.y / p.z);
        let [k1, k2, p1, p2, k3] = self.dist;
        let r2 = x * x + y * y;
        let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
        let xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
        let yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
        Vector2::new(self.fx * (xd + self.skew * yd) + self.cx, self.fy * yd + self.cy)
    }

    /// [`Camera::project_camera_point`] for a camera without lens distortion.
    #[inline]
    pub fn project_undistorted(&self, p: &Vector3<f64>) -> Vector2<f64> {
        let (x, y) = (p.x / p.z, p.y / p.z);
        Vector2::new(self.fx * (x + self.skew * y) + self.cx, self.fy * y + self.cy)
    }

    /// Pixel of a world point, or None behind the camera.
    #[inline]
    pub fn project(&self, point_world: &Vector3<f64>) -> Option<Vector2<f64>> {
        let p = self.to_camera(point_world);
        (p.z > 1e-6).then(|| self.project_camera_point(&p))
    }

    /// Unit direction, in the world, of the ray through a pixel (distortion inverted by
    /// fixed-point iteration).
    pub fn ray(&self, pixel: &Vector2<f64>) -> Vector3<f64> {
        let yd = (pixel.y - self.cy) / self.fy;
        let xd = (pixel.x - self.cx) / self.fx - self.skew * yd;
        let [k1, k2, p1, p2, k3] = self.dist;
        let (mut x, mut y) = (xd, yd);
        for _ in 0..30 {
            let r2 = x * x + y * y;
            let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
            let dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
            let dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
            x = (xd - dx) / radial;
            y = (yd - dy) / radial;
        }
        (self.rotation.transpose() * Vector3::new(x, y, 1.0)).normalize()
    }

    /// The camera for images downscaled by `factor` (pixel centres stay centred).
    pub fn downscaled(&self, factor: u32) -> Camera {
        let k = factor as f64;
        Camera {
            width: self.width.div_ceil(factor),
            height: self.height.div_ceil(factor),
            fx: self.fx / k,
            fy: self.fy / k,
            cx: (self.cx + 0.5) / k - 0.5,
            cy: (self.cy + 0.5) / k - 0.5,
            ..self.clone()
        }
    }
}

/// The stored form of one camera in the project's JSON.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    name: String,
    width: u32,
    height: u32,
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
    #[serde(default)]
    skew: f64,
    #[serde(default)]
    dist: [f64; 5],
    camera_from_world: Extrinsics,
}

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Extrinsics {
    rotation: [[f64; 3]; 3],
    translation_m: [f64; 3],
}

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct CamerasFile {
    cameras: Vec<CameraFile>,
}

impl From<&Camera> for CameraFile {
    fn from(c: &Camera) -> Self {
        let r = &c.rotation;
        CameraFile {
            name: c.name.clone(),
            width: c.width,
            height: c.height,
            fx: c.fx,
            fy: c.fy,
            cx: c.cx,
            cy: c.cy,
            skew: c.skew,
            dist: c.dist,
            camera_from_world: Extrinsics {
                rotation: [[r[(0, 0)], r[(0, 1)], r[(0, 2)]], [r[(1, 0)], r[(1, 1)], r[(1, 2)]], [r[(2, 0)], r[(2, 1)], r[(2, 2)]]],
                translation_m: [c.translation.x, c.translation.y, c.translation.z],
            },
        }
    }
}

impl From<CameraFile> for Camera {
    fn from(c: CameraFile) -> Self {
        let r = c.camera_from_world.rotation;
        Camera {
            name: c.name,
            width: c.width,
            height: c.height,
            fx: c.fx,
            fy: c.fy,
            cx: c.cx,
            cy: c.cy,
            skew: c.skew,
            dist: c.dist,
            rotation: Matrix3::new(r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2]),
            translation: Vector3::from(c.camera_from_world.translation_m),
        }
    }
}

/// Cameras as the project's JSON text.
pub fn cameras_to_json(cameras: &[Camera]) -> String {
    let file = CamerasFile { cameras: cameras.iter().map(CameraFile::from).collect() };
    serde_json::to_string_pretty(&file).unwrap_or_default()
}

/// Cameras from the project's JSON (`{"cameras": [...]}`, or a bare list); `source` names it in errors.
pub fn cameras_from_json_value(value: serde_json::Value, source: &Path) -> Result<Vec<Camera>, VisionError> {
    let file: CamerasFile = serde_path_to_error::deserialize(value)
        .map_err(|e| VisionError::format(source, body::quote::field_error(&e)))?;
    let cameras: Vec<Camera> = file.cameras.into_iter().map(Camera::from).collect();
    for camera in &cameras {
        camera.validate().map_err(|e| VisionError::format(source, e))?;
    }
    check_unique_names(&cameras).map_err(|e| VisionError::format(source, e))?;
    Ok(cameras)
}

/// Checks that no two cameras share a name (their masks would go into one folder).
pub fn check_unique_names(cameras: &[Camera]) -> Result<(), String> {
    let mut seen = std::collections::HashSet::new();
    match cameras.iter().find(|c| !seen.insert(c.name.as_str())) {
        Some(c) => Err(format!("two cameras are named `{}`: camera names must be unique", excerpt(&c.name))),
        None => Ok(()),
    }
}

/// Reads the project's camera JSON.
pub fn load_cameras_json(path: &Path) -> Result<Vec<Camera>, VisionError> {
    let text = body::bounds::read_text(path).map_err(|e| VisionError::io(path, e))?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| VisionError::format(path, body::quote::json_error(&e)))?;
    cameras_from_json_value(value, path)
}

/// Reads a Bouguet `.cal` file: one number per line, fc (2), cc (2), alpha_c, kc (5), R
/// world-to-camera (9, row-major), T (3, millimetres), optionally om (3). The world is in
/// millimetres there and metres here. `.cal` files hold no image size: `width` × `height` gives it.
pub fn load_bouguet_cal(path: &Path, name: &str, width: u32, height: u32) -> Result<Camera, VisionError> {
    let text = body::bounds::read_text(path).map_err(|e| VisionError::io(path, e))?;
    let mut values = Vec::new();
    for (n, line) in text.lines().enumerate() {
        for word in line.split_whitespace() {
            values.push(word.parse::<f64>().map_err(|_| VisionError::format(path, format!("line {}: `{}` is not a number", n + 1, excerpt(word))))?);
        }
    }
    if values.len() != 22 && values.len() != 25 {
        return Err(VisionError::format(path, format!("expected 22 or 25 numbers (fc, cc, alpha_c, kc, R, T[, om]), found {}", values.len())));
    }
    let v = &values;
    let camera = Camera {
        name: name.to_string(),
        width,
        height,
        fx: v[0],
        fy: v[1],
        cx: v[2],
        cy: v[3],
        skew: v[4],
        dist: [v[5], v[6], v[7], v[8], v[9]],
        rotation: Matrix3::new(v[10], v[11], v[12], v[13], v[14], v[15], v[16], v[17], v[18]),
        translation: Vector3::new(v[19], v[20], v[21]) / 1000.0,
    };
    camera.validate().map_err(|e| VisionError::format(path, e))?;
    Ok(camera)
}

/// A matrix of an OpenCV `FileStorage` file: its name, rows, columns and row-major values.
type NamedMatrix = (String, usize, usize, Vec<f64>);

/// Matrices of an OpenCV `FileStorage` YAML file (`name: !!opencv-matrix` with `rows`, `cols`,
/// `data: [...]`), by name.
fn opencv_matrices(text: &str, path: &Path) -> Result<Vec<NamedMatrix>, VisionError> {
    let mut out = Vec::new();
    let lines: Vec<&str> = text.lines().collect();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i].trim();
        if let Some((name, rest)) = line.split_once(':') {
            if rest.contains("!!opencv-matrix") {
                let (mut rows, mut cols, mut data) = (0usize, 0usize, String::new());
                let mut j = i + 1;
                while j < lines.len() {
                    let l = lines[j].trim();
                    if let Some(r) = l.strip_prefix("rows:") {
                        rows = r.trim().parse().unwrap_or(0);
                    } else if let Some(c) = l.strip_prefix("cols:") {
                        cols = c.trim().parse().unwrap_or(0);
                    } else if let Some(d) = l.strip_prefix("data:") {
                        data.push_str(d);
                        while !data.contains(']') && j + 1 < lines.len() {
                            j += 1;
                            data.push_str(lines[j]);
                        }
                        break;
                    } else if l.strip_prefix("dt:").is_none() {
                        break;
                    }
                    j += 1;
                }
                let numbers: Vec<f64> = data
                    .trim()
                    .trim_start_matches('[')
                    .trim_end_matches(']')
                    .split(',')
                    .filter(|s| !s.trim().is_empty())
                    .map(|s| s.trim().parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| VisionError::format(path, format!("line {}: matrix `{name}` has a value that is not a number", i + 1)))?;
                if rows * cols != numbers.len() {
                    return Err(VisionError::format(path, format!("line {}: matrix `{name}` is {rows}x{cols} but has {} values", i + 1, numbers.len())));
                }
                out.push((name.trim().to_string(), rows, cols, numbers));
                i = j;
            }
        }
        i += 1;
    }
    Ok(out)
}

/// Reads OpenCV-style calibration (`intri.yml` with `K_<cam>`, `dist_<cam>`; `extri.yml` with
/// `R_<cam>` (a Rodrigues vector) or `Rot_<cam>` (a matrix), and `T_<cam>` in metres). The files
/// hold no image size: `width` × `height` gives it.
pub fn load_opencv_yaml(intrinsics: &Path, extrinsics: &Path, width: u32, height: u32) -> Result<Vec<Camera>, VisionError> {
    let read = |p: &Path| body::bounds::read_text(p).map_err(|e| VisionError::io(p, e));
    let intri = opencv_matrices(&read(intrinsics)?, intrinsics)?;
    let extri = opencv_matrices(&read(extrinsics)?, extrinsics)?;
    let find = |list: &[(String, usize, usize, Vec<f64>)], name: &str| list.iter().find(|m| m.0 == name).map(|m| m.3.clone());
    let mut cameras = Vec::new();
    for (key, _, _, k) in intri.iter().filter(|m| m.0.starts_with("K_")) {
        let name = &key[2..];
        if k.len() != 9 {
            return Err(VisionError::format(intrinsics, format!("`{}` must be 3x3", excerpt(key))));
        }
        let mut dist = [0.0; 5];
        if let Some(d) = find(&intri, &format!("dist_{name}")) {
            for (slot, value) in dist.iter_mut().zip(d) {
                *slot = value;
            }
        }
        let rotation = match (find(&extri, &format!("Rot_{name}")), find(&extri, &format!("R_{name}"))) {
            (Some(r), _) if r.len() == 9 => Matrix3::from_row_slice(&r),
            (_, Some(r)) if r.len() == 3 => *Rotation3::new(Vector3::new(r[0], r[1], r[2])).matrix(),
            (_, Some(r)) if r.len() == 9 => Matrix3::from_row_slice(&r),
            _ => return Err(VisionError::format(extrinsics, format!("no `R_…` or `Rot_…` for camera `{}`", excerpt(name)))),
        };
        let t = find(&extri, &format!("T_{name}")).filter(|t| t.len() == 3).ok_or_else(|| VisionError::format(extrinsics, format!("no 3-vector `T_…` for camera `{}`", excerpt(name))))?;
        let camera = Camera {
            name: name.to_string(),
            width,
            height,
            fx: k[0],
            fy: k[4],
            cx: k[2],
            cy: k[5],
            skew: if k[0] != 0.0 { k[1] / k[0] } else { 0.0 },
            dist,
            rotation,
            translation: Vector3::new(t[0], t[1], t[2]),
        };
        camera.validate().map_err(|e| VisionError::format(extrinsics, e))?;
        cameras.push(camera);
    }
    if cameras.is_empty() {
        return Err(VisionError::format(intrinsics, "no `K_<camera>` matrices"));
    }
    check_unique_names(&cameras).map_err(|e| VisionError::format(intrinsics, e))?;
    Ok(cameras)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera {
            name: "C1".into(),
            width: 640,
            height: 480,
            fx: 580.0,
            fy: 585.0,
            cx: 321.0,
            cy: 239.0,
            skew: 0.001,
            dist: [-0.3, 0.14, 0.001, -0.002, 0.01],
            rotation: *Rotation3::from_euler_angles(0.3, -0.2, 1.1).matrix(),
            translation: Vector3::new(0.1, -0.4, 4.0),
        }
    }

    #[test]
    fn json_round_trip_projects_identically() {
        let cams = vec![camera()];
        let path = Path::new("cams.json");
        let back = cameras_from_json_value(serde_json::from_str(&cameras_to_json(&cams)).unwrap(), path).unwrap();
        for p in [Vector3::new(0.2, 0.1, 1.0), Vector3::new(-0.5, 0.3, 0.2)] {
            let (a, b) = (cams[0].project(&p).unwrap(), back[0].project(&p).unwrap());
            assert!((a - b).norm() < 1e-9);
        }
    }

    #[test]
    fn non_orthonormal_rotation_is_refused() {
        let mut bad = camera();
        bad.rotation[(0, 0)] *= 1.1;
        let value = serde_json::from_str(&cameras_to_json(&[bad])).unwrap();
        let err = cameras_from_json_value(value, Path::new("cams.json")).unwrap_err().to_string();
        assert!(err.contains("cams.json") && err.contains("orthonormal"), "{err}");
    }

    #[test]
    fn rays_invert_projection() {
        let c = camera();
        let p = Vector3::new(0.3, -0.2, 0.9);
        let ray = c.ray(&c.project(&p).unwrap());
        let to_point = (p - c.center()).normalize();
        assert!((ray - to_point).norm() < 1e-9);
    }

    #[test]
    fn downscaling_keeps_pixel_centres() {
        let c = camera();
        let d = c.downscaled(4);
        let p = Vector3::new(0.1, 0.2, 1.0);
        let (full, small) = (c.project(&p).unwrap(), d.project(&p).unwrap());
        assert!(((full.x + 0.5) / 4.0 - 0.5 - small.x).abs() < 1e-9);
        assert_eq!((d.width, d.height), (160, 120));
    }

    #[test]
    fn opencv_yaml_reads_intrinsics_and_extrinsics() {
        let dir = std::env::temp_dir().join(format!("dynatrack-yml-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let intri = dir.join("intri.yml");
        let extri = dir.join("extri.yml");
        std::fs::write(&intri, "%YAML:1.0\n---\nK_01: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [ 500., 0., 320.,\n 0., 510., 240., 0., 0., 1. ]\ndist_01: !!opencv-matrix\n  rows: 1\n  cols: 5\n  dt: d\n  data: [ -0.1, 0.01, 0., 0., 0. ]\n").unwrap();
        std::fs::write(&extri, "%YAML:1.0\n---\nR_01: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n  data: [ 0.1, -0.2, 0.05 ]\nT_01: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n  data: [ 0.5, 0.2, 3.0 ]\n").unwrap();
        let cams = load_opencv_yaml(&intri, &extri, 640, 480).unwrap();
        assert_eq!(cams.len(), 1);
        assert_eq!(cams[0].name, "01");
        assert_eq!((cams[0].fx, cams[0].fy, cams[0].cx), (500.0, 510.0, 320.0));
        assert_eq!(cams[0].dist[0], -0.1);
        assert!((cams[0].translation.z - 3.0).abs() < 1e-12);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
