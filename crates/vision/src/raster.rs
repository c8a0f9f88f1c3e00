//! The figure's silhouette in a view: every visual shape of a pose projected into the camera and
//! filled into a bit-packed mask, row by row at pixel centres, spans written as whole words.
//!
//! Each shape is convex (a tapered elliptical cylinder, an ellipsoid), so its image is convex:
//! it is computed from the image conics of the end caps and ellipsoids, exactly through a camera
//! without distortion, and through a distorted lens with the lens linearized about each cap.

use crate::camera::Camera;
use crate::mask::Mask;
use body::{Figure, Frames, VisualShape};
use nalgebra::{Matrix3, Vector2, Vector3};

/// Fills `mask` (the camera's size) with the silhouette of the figure at `frames`: the shapes
/// placed ([`PlacedShapes`]) and rendered ([`render_placed`]). To render one pose into several
/// views, place it once and call [`render_placed`] per view.
pub fn render_silhouette(figure: &Figure, frames: &Frames, camera: &Camera, mask: &mut Mask) {
    let mut shapes = PlacedShapes::default();
    shapes.place(figure, frames);
    render_placed(&shapes, camera, mask);
}

/// Fills `mask` (the camera's size) with the silhouette of placed shapes, from their image
/// conics. Nothing is allocated.
///
/// In homogeneous pixel coordinates (`K p` for a point `p` in camera coordinates) an end cap
/// `c + cos θ a + sin θ b` is the ellipse whose dual conic is `a aᵀ + b bᵀ − c cᵀ` (each mapped
/// by K), and an ellipsoid `c + M u` (|u| = 1) the one whose dual conic is `M Mᵀ − c cᵀ`
/// (Hartley and Zisserman, §8.3). A tapered cylinder's image is the convex hull of its caps'
/// ellipses: a row's span there runs from the leftmost to the rightmost of the ellipses' spans
/// and of its crossings of the two lines joining the caps' grazing points, which are the hull's
/// tangents. Each row costs a square root per ellipse and a multiplication per tangent; no
/// outline points are projected. Through a distorted lens each cap and ellipsoid is mapped by
/// the lens linearized about its own centre (`PixelMap`), so that it stays an ellipse; the
/// tangents are straight, as a hull's edges are.
pub fn render_placed(shapes: &PlacedShapes, camera: &Camera, mask: &mut Mask) {
    mask.clear();
    let distorted = camera.dist.iter().any(|&k| k != 0.0);
    let map_at = |p: &Vector3<f64>| if distorted { PixelMap::linearized(camera, p) } else { Some(PixelMap::Pinhole) };
    for shape in &shapes.shapes {
        // A shape reaching behind the camera is left out.
        match shape {
            Placed::Cylinder { start, end, major, minor, start_radii, end_radii } => {
                let [near, far] = cylinder_caps(camera, start, end, major, minor, start_radii, end_radii);
                let in_pixels = |cap: &Cap| map_at(&cap.center).map(|m| Cap { center: m.apply(camera, &cap.center), a: m.apply(camera, &cap.a), b: m.apply(camera, &cap.b) });
                let (Some(near), Some(far)) = (in_pixels(&near), in_pixels(&far)) else { continue };
                if let (Some(near_ellipse), Some(far_ellipse)) = (RowEllipse::new(&[near.a, near.b], &near.center), RowEllipse::new(&[far.a, far.b], &far.center)) {
                    let pixel = |p: Vector3<f64>| Vector2::new(p.x / p.z, p.y / p.z);
                    let tangent = |side: f64| RowSegment::new(pixel(near.center + near.a * side), pixel(far.center + far.a * side));
                    fill_shape(&[near_ellipse, far_ellipse], &[tangent(1.0), tangent(-1.0)], mask);
                }
            }
            Placed::Ellipsoid { center, rotation, semi_axes } => {
                let c = camera.to_camera(center);
                let Some(map) = map_at(&c) else { continue };
                let m = camera.rotation * rotation;
                let axis = |i: usize| map.apply(camera, &(m.column(i) * semi_axes[i]));
                if let Some(ellipse) = RowEllipse::new(&[axis(0), axis(1), axis(2)], &map.apply(camera, &c)) {
                    fill_shape(&[ellipse], &[], mask);
                }
            }
        }
    }
}

/// How a point (or direction) in camera coordinates becomes homogeneous pixel coordinates
/// `(u w, v w, w)`, `w` its depth: a linear map, so that ellipses stay ellipses.
#[derive(Clone, Copy)]
enum PixelMap {
    /// The intrinsics K, exact for a camera without distortion.
    Pinhole,
    /// The distorted projection linearized about a point: the rows giving `u w` and `v w`.
    Linearized([Vector3<f64>; 2]),
}

impl PixelMap {
    /// The projection through a distorted lens linearized about `p` (camera coordinates, in
    /// front): `pixel(m) ≈ pixel(n) + J (m − n)` for normalized coordinates m near n = p/p_z,
    /// with J by central differences. Its error grows with the square of the distance from `p`:
    /// each cap and the head are mapped about their own centres. None behind the camera.
    fn linearized(camera: &Camera, p: &Vector3<f64>) -> Option<Self> {
        if p.z <= 1e-6 {
            return None;
        }
        const STEP: f64 = 1e-6;
        let (x, y) = (p.x / p.z, p.y / p.z);
        let project = |x: f64, y: f64| camera.project_camera_point(&Vector3::new(x, y, 1.0));
        let at = project(x, y);
        let along_x = (project(x + STEP, y) - project(x - STEP, y)) / (2.0 * STEP);
        let along_y = (project(x, y + STEP) - project(x, y - STEP)) / (2.0 * STEP);
        let row = |i: usize| Vector3::new(along_x[i], along_y[i], at[i] - along_x[i] * x - along_y[i] * y);
        Some(PixelMap::Linearized([row(0), row(1)]))
    }

    /// `p` (camera coordinates) in homogeneous pixel coordinates; its depth is unchanged.
    fn apply(&self, camera: &Camera, p: &Vector3<f64>) -> Vector3<f64> {
        match self {
            PixelMap::Pinhole => Vector3::new(camera.fx * (p.x + camera.skew * p.y) + camera.cx * p.z, camera.fy * p.y + camera.cy * p.z, p.z),
            PixelMap::Linearized([u, v]) => Vector3::new(u.dot(p), v.dot(p), p.z),
        }
    }
}

/// A figure's visual shapes placed in the world for one pose, m: what every view of that pose
/// shares. Reused between poses, so that placing allocates nothing once it has grown.
#[derive(Default)]
pub struct PlacedShapes {
    shapes: Vec<Placed>,
}

/// One visual shape in the world.
enum Placed {
    /// Its end caps' centres, the unit axes of its cross-section (major, minor), and each cap's
    /// semi-axes along them.
    Cylinder { start: Vector3<f64>, end: Vector3<f64>, major: Vector3<f64>, minor: Vector3<f64>, start_radii: [f64; 2], end_radii: [f64; 2] },
    /// Its centre, its segment's rotation and its semi-axes in that frame.
    Ellipsoid { center: Vector3<f64>, rotation: Matrix3<f64>, semi_axes: Vector3<f64> },
}

impl PlacedShapes {
    /// Places the figure's visual shapes at `frames`.
    pub fn place(&mut self, figure: &Figure, frames: &Frames) {
        self.shapes.clear();
        self.shapes.extend(figure.visual_shapes().iter().map(|attached| {
            let rotation = frames.rotation[attached.segment.index()];
            let origin = frames.origin[attached.segment.index()];
            match &attached.shape {
                VisualShape::TaperedCylinder { start, end, start_radii, end_radii, major_direction } => {
                    let (start, end) = (origin + rotation * start, origin + rotation * end);
                    let axis = (end - start).normalize();
                    let major = rotation * major_direction;
                    let major = (major - axis * axis.dot(&major)).normalize();
                    Placed::Cylinder { start, end, major, minor: axis.cross(&major), start_radii: *start_radii, end_radii: *end_radii }
                }
                VisualShape::Ellipsoid { center, semi_axes } => Placed::Ellipsoid { center: origin + rotation * center, rotation, semi_axes: *semi_axes },
            }
        }));
    }
}

/// A tapered cylinder's two end caps in camera coordinates: each cap's centre and two conjugate
/// semi-axes `a`, `b` (the cap is `centre + cos θ · a + sin θ · b`), rotated so that `θ = 0`
/// and `θ = π` are where the view grazes the side, so that the limb's projected width is exact
/// and does not change when it twists about its axis.
fn cylinder_caps(camera: &Camera, start: &Vector3<f64>, end: &Vector3<f64>, major: &Vector3<f64>, minor: &Vector3<f64>, start_radii: &[f64; 2], end_radii: &[f64; 2]) -> [Cap; 2] {
    let (major, minor) = (camera.rotation * major, camera.rotation * minor);
    let cap = |center: &Vector3<f64>, radii: &[f64; 2]| {
        let center = camera.to_camera(center);
        // The side's normal (b cos φ, a sin φ) is square to the view (the centre, in camera
        // coordinates) at φ0 and φ0 + π: (cos φ0, sin φ0) ∝ (a v·minor, −b v·major).
        let (cos_phase, sin_phase) = (radii[0] * center.dot(&minor), -radii[1] * center.dot(&major));
        let norm = (cos_phase * cos_phase + sin_phase * sin_phase).sqrt();
        let (cos_phase, sin_phase) = if norm > 0.0 { (cos_phase / norm, sin_phase / norm) } else { (1.0, 0.0) };
        let (major, minor) = (major * radii[0], minor * radii[1]);
        Cap { center, a: major * cos_phase + minor * sin_phase, b: minor * cos_phase - major * sin_phase }
    };
    [cap(start, start_radii), cap(end, end_radii)]
}

/// An ellipse in space, `center + cos θ · a + sin θ · b`: in camera coordinates (m), or those
/// mapped by the intrinsics (homogeneous pixel coordinates).
struct Cap {
    center: Vector3<f64>,
    a: Vector3<f64>,
    b: Vector3<f64>,
}

/// An ellipse in the image, row by row: at row v its span is `centre(v) ± √half²(v)`, both
/// polynomials in v (px).
#[derive(Clone, Copy)]
struct RowEllipse {
    /// centre(v) = center[0] + center[1] v.
    center: [f64; 2],
    /// half²(v) = half_squared[0] + half_squared[1] v + half_squared[2] v².
    half_squared: [f64; 3],
    /// The rows it spans, top first.
    rows: (f64, f64),
}

impl RowEllipse {
    /// The image of the points `center + Σ u_i axes_i` with |u| = 1 (a cap for two axes, an
    /// ellipsoid for three; homogeneous pixel coordinates), or None unless every such point is
    /// in front of the camera.
    fn new(axes: &[Vector3<f64>], center: &Vector3<f64>) -> Option<Self> {
        // In front: the shape's lowest depth is its centre's less its support along z.
        let reach_z = axes.iter().map(|a| a.z * a.z).sum::<f64>().sqrt();
        if center.z - reach_z <= 1e-6 {
            return None;
        }
        // The dual conic's six entries, d_ij = Σ a_i a_j − c_i c_j.
        let entry = |i: usize, j: usize| axes.iter().fold(-center[i] * center[j], |sum, a| sum + a[i] * a[j]);
        let (d00, d01, d02, d11, d12, d22) = (entry(0, 0), entry(0, 1), entry(0, 2), entry(1, 1), entry(1, 2), entry(2, 2));
        // The point conic is the dual's adjugate (its inverse up to scale: only its roots matter).
        let c00 = d11 * d22 - d12 * d12;
        let c01 = d02 * d12 - d01 * d22;
        let c02 = d01 * d12 - d02 * d11;
        let c11 = d00 * d22 - d02 * d02;
        let c12 = d01 * d02 - d00 * d12;
        let c22 = d00 * d11 - d01 * d01;
        // Row v: c00 u² + 2 (c01 v + c02) u + (c11 v² + 2 c12 v + c22) = 0.
        if c00 == 0.0 {
            return None;
        }
        let inverse_squared = 1.0 / (c00 * c00);
        let half_squared = [(c02 * c02 - c00 * c22) * inverse_squared, 2.0 * (c01 * c02 - c00 * c12) * inverse_squared, (c01 * c01 - c00 * c11) * inverse_squared];
        let [q0, q1, q2] = half_squared;
        let discriminant = q1 * q1 - 4.0 * q2 * q0;
        // An ellipse narrows to nothing at both ends (q2 < 0) and spans some rows.
        if !(q2 < 0.0 && discriminant > 0.0) {
            return None;
        }
        let root = discriminant.sqrt();
        let (v_a, v_b) = ((-q1 + root) / (2.0 * q2), (-q1 - root) / (2.0 * q2));
        Some(Self { center: [-c02 / c00, -c01 / c00], half_squared, rows: (v_a.min(v_b), v_a.max(v_b)) })
    }

    /// The span at row v, or None off the ellipse.
    #[inline]
    fn span(&self, v: f64) -> Option<(f64, f64)> {
        let [q0, q1, q2] = self.half_squared;
        let half_squared = q0 + v * (q1 + v * q2);
        (half_squared > 0.0).then(|| {
            let (center, half) = (self.center[0] + self.center[1] * v, half_squared.sqrt());
            (center - half, center + half)
        })
    }
}

/// A line segment in the image, row by row.
#[derive(Clone, Copy)]
struct RowSegment {
    /// Its top and bottom rows (px).
    rows: (f64, f64),
    /// u at the top row, and du/dv.
    u: f64,
    slope: f64,
}

impl RowSegment {
    /// A segment no row crosses.
    const NONE: RowSegment = RowSegment { rows: (f64::INFINITY, f64::NEG_INFINITY), u: 0.0, slope: 0.0 };

    /// The segment between two pixels; one no row crosses when it is level (its ends then lie
    /// on the caps' ellipses, which cover it).
    fn new(p: Vector2<f64>, q: Vector2<f64>) -> Self {
        let (top, bottom) = if p.y <= q.y { (p, q) } else { (q, p) };
        let dv = bottom.y - top.y;
        if dv > 1e-9 {
            RowSegment { rows: (top.y, bottom.y), u: top.x, slope: (bottom.x - top.x) / dv }
        } else {
            Self::NONE
        }
    }

    /// Where row v crosses it, or None.
    #[inline]
    fn crossing(&self, v: f64) -> Option<f64> {
        (self.rows.0..=self.rows.1).contains(&v).then_some(self.u + (v - self.rows.0) * self.slope)
    }
}

/// Fills one convex shape's image, the hull of its ellipses and tangents (the lines joining
/// them), at every pixel centre inside: each row's span runs from the leftmost of the pieces'
/// spans and crossings to the rightmost.
fn fill_shape<const ELLIPSES: usize, const TANGENTS: usize>(ellipses: &[RowEllipse; ELLIPSES], tangents: &[RowSegment; TANGENTS], mask: &mut Mask) {
    // The tangents' ends lie on the ellipses: the ellipses alone bound the rows.
    let (mut top, mut bottom) = (f64::INFINITY, f64::NEG_INFINITY);
    for e in ellipses {
        top = top.min(e.rows.0);
        bottom = bottom.max(e.rows.1);
    }
    let first_row = top.ceil().max(0.0);
    let last_row = bottom.floor().min(mask.height() as f64 - 1.0);
    if !(first_row <= last_row) {
        return;
    }
    mask.set_spans(first_row as u32..last_row as u32 + 1, |row| {
        let v = row as f64;
        let (mut left, mut right) = (f64::INFINITY, f64::NEG_INFINITY);
        for ellipse in ellipses {
            if let Some((l, r)) = ellipse.span(v) {
                left = if l < left { l } else { left };
                right = if r > right { r } else { right };
            }
        }
        for tangent in tangents {
            if let Some(u) = tangent.crossing(v) {
                left = if u < left { u } else { left };
                right = if u > right { u } else { right };
            }
        }
        if left > right {
            return (0, 0);
        }
        (left.ceil() as i64, right.floor() as i64 + 1)
    });
}

impl Placed {
    /// Whether a world point lies inside.
    fn contains(&self, p: &Vector3<f64>) -> bool {
        match self {
            Placed::Cylinder { start, end, major, minor, start_radii, end_radii } => {
                let length = (end - start).norm();
                let d = p - start;
                let t = d.dot(&((end - start) / length)) / length;
                if !(0.0..=1.0).contains(&t) {
                    return false;
                }
                let (a, b) = (start_radii[0] + t * (end_radii[0] - start_radii[0]), start_radii[1] + t * (end_radii[1] - start_radii[1]));
                (d.dot(major) / a).powi(2) + (d.dot(minor) / b).powi(2) <= 1.0
            }
            Placed::Ellipsoid { center, rotation, semi_axes } => (rotation.transpose() * (p - center)).component_div(semi_axes).norm_squared() <= 1.0,
        }
    }

    /// Its bounding sphere: centre and radius, m.
    fn bounding_sphere(&self) -> (Vector3<f64>, f64) {
        match self {
            Placed::Cylinder { start, end, start_radii, end_radii, .. } => {
                let radius = start_radii.iter().chain(end_radii).fold(0.0f64, |m, r| m.max(*r));
                (0.5 * (start + end), 0.5 * (end - start).norm() + radius)
            }
            Placed::Ellipsoid { center, semi_axes, .. } => (*center, semi_axes.max()),
        }
    }
}

/// A reference silhouette by brute force, for tests of [`render_silhouette`]: for every pixel,
/// the ray through its centre is marched in steps of `step_m` through each shape's bounding
/// sphere and the pixel is set when a sample falls inside the shape.
pub fn reference_silhouette(figure: &Figure, frames: &Frames, camera: &Camera, step_m: f64) -> Mask {
    let mut mask = Mask::new(camera.width, camera.height);
    let eye = camera.center();
    let mut shapes = PlacedShapes::default();
    shapes.place(figure, frames);
    let placed: Vec<_> = shapes.shapes.iter().map(|shape| (shape, shape.bounding_sphere())).collect();
    for y in 0..camera.height {
        for x in 0..camera.width {
            let ray = camera.ray(&Vector2::new(x as f64, y as f64));
            let hit = placed.iter().any(|(shape, (center, radius))| {
                let along = (center - eye).dot(&ray);
                let miss_squared = (center - eye).norm_squared() - along * along;
                if miss_squared > radius * radius || along <= 0.0 {
                    return false;
                }
                let half = (radius * radius - miss_squared).sqrt();
                let steps = (2.0 * half / step_m).ceil() as usize;
                (0..=steps).any(|k| shape.contains(&(eye + ray * (along - half + k as f64 * step_m))))
            });
            if hit {
                mask.set(x, y);
            }
        }
    }
    mask
}
