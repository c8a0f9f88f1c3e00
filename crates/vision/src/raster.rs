//! The figure's silhouette in a view: every visual shape of a pose projected into the camera and
//! filled into a bit-packed mask, row by row at pixel centres, spans written as whole words.
//!
//! Each shape is convex (a tapered elliptical cylinder, an ellipsoid), so its image is convex.
//! Through a camera without distortion it is computed exactly from the image conics of the end
//! caps and ellipsoids; through a distorted lens, as the convex hull of projected outline points.

use crate::camera::Camera;
use crate::mask::Mask;
use body::{Figure, Frames, VisualShape};
use nalgebra::{Matrix3, Vector2, Vector3};

/// Points per end cap of a tapered cylinder through a distorted lens (even, so both grazing
/// points are included). The limb's width comes from the grazing points and is exact; between
/// points the cap's end falls short by at most 1 − cos(π/8) of its radius, 8 % (a fifth of a
/// working pixel on a forearm 3 m away). 8 instead of 10 points made the likelihood a fifth
/// faster.
pub const CAP_POINTS: usize = 8;
/// Points on the rim of an ellipsoid through a distorted lens.
pub const RIM_POINTS: usize = 16;

/// `(cos, sin)` of `N` equally spaced angles from 0.
const fn unit_circle<const N: usize>() -> [(f64, f64); N] {
    // const fn cannot call sin/cos: a Taylor series to well below f64 precision at |x| ≤ π.
    let mut out = [(0.0, 0.0); N];
    let mut k = 0;
    while k < N {
        let mut x = 2.0 * std::f64::consts::PI * k as f64 / N as f64;
        if x > std::f64::consts::PI {
            x -= 2.0 * std::f64::consts::PI;
        }
        let (mut sin, mut cos, mut term_s, mut term_c) = (0.0, 0.0, x, 1.0);
        let mut i = 1;
        while i < 40 {
            sin += term_s;
            cos += term_c;
            term_s *= -x * x / ((2 * i) as f64 * (2 * i + 1) as f64);
            term_c *= -x * x / ((2 * i - 1) as f64 * (2 * i) as f64);
            i += 1;
        }
        out[k] = (cos, sin);
        k += 1;
    }
    out
}

const UNIT_CIRCLE_CAP: [(f64, f64); CAP_POINTS] = unit_circle::<CAP_POINTS>();
const UNIT_CIRCLE_RIM: [(f64, f64); RIM_POINTS] = unit_circle::<RIM_POINTS>();

/// Outline points of a tapered cylinder: both end caps.
const CYLINDER_POINTS: usize = 2 * CAP_POINTS;

/// Fills `mask` (the camera's size) with the silhouette of the figure at `frames`: the shapes
/// placed ([`PlacedShapes`]) and rendered ([`render_placed`]). To render one pose into several
/// views, place it once and call [`render_placed`] per view.
pub fn render_silhouette(figure: &Figure, frames: &Frames, camera: &Camera, mask: &mut Mask) {
    let mut shapes = PlacedShapes::default();
    shapes.place(figure, frames);
    render_placed(&shapes, camera, mask);
}

/// Fills `mask` (the camera's size) with the silhouette of placed shapes. Nothing is allocated.
///
/// A camera without lens distortion maps each end cap and each ellipsoid to an exact ellipse in
/// the image, so its shapes are filled from their image conics (`render_conics`); through a
/// distorted lens they are not conics, and the shapes' outlines are projected point by point
/// (`render_outlines`).
pub fn render_placed(shapes: &PlacedShapes, camera: &Camera, mask: &mut Mask) {
    mask.clear();
    if camera.dist.iter().any(|&k| k != 0.0) {
        render_outlines(shapes, camera, mask);
    } else {
        render_conics(shapes, camera, mask);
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

/// [`render_silhouette`] for a camera without distortion. In homogeneous pixel coordinates
/// (`K p` for a point `p` in camera coordinates) an end cap `c + cos θ a + sin θ b` is the
/// ellipse whose dual conic is `a aᵀ + b bᵀ − c cᵀ` (each mapped by K), and an ellipsoid
/// `c + M u` (|u| = 1) the one whose dual conic is `M Mᵀ − c cᵀ` (Hartley and Zisserman, §8.3).
/// A tapered cylinder's image is the convex hull of its caps' ellipses: a row's span there runs
/// from the leftmost to the rightmost of the ellipses' spans and of its crossings of the two
/// lines joining the caps' grazing points, which are the hull's tangents. Each row costs a
/// square root per ellipse and a multiplication per tangent; no outline points are projected.
fn render_conics(shapes: &PlacedShapes, camera: &Camera, mask: &mut Mask) {
    for shape in &shapes.shapes {
        // A shape reaching behind the camera is left out.
        match shape {
            Placed::Cylinder { start, end, major, minor, start_radii, end_radii } => {
                let [near, far] = cylinder_caps(camera, start, end, major, minor, start_radii, end_radii);
                let in_pixels = |cap: &Cap| Cap { center: homogeneous_pixel(camera, &cap.center), a: homogeneous_pixel(camera, &cap.a), b: homogeneous_pixel(camera, &cap.b) };
                let (near, far) = (in_pixels(&near), in_pixels(&far));
                if let (Some(near_ellipse), Some(far_ellipse)) = (RowEllipse::new(&[near.a, near.b], &near.center), RowEllipse::new(&[far.a, far.b], &far.center)) {
                    let pixel = |p: Vector3<f64>| Vector2::new(p.x / p.z, p.y / p.z);
                    let tangent = |side: f64| RowSegment::new(pixel(near.center + near.a * side), pixel(far.center + far.a * side));
                    fill_shape(&[near_ellipse, far_ellipse], &[tangent(1.0), tangent(-1.0)], mask);
                }
            }
            Placed::Ellipsoid { center, rotation, semi_axes } => {
                let c = homogeneous_pixel(camera, &camera.to_camera(center));
                let m = camera.rotation * rotation;
                let axis = |i: usize| homogeneous_pixel(camera, &(m.column(i) * semi_axes[i]));
                if let Some(ellipse) = RowEllipse::new(&[axis(0), axis(1), axis(2)], &c) {
                    fill_shape(&[ellipse], &[], mask);
                }
            }
        }
    }
}

/// `K p`: a point (or direction) in camera coordinates in homogeneous pixel coordinates; its
/// depth is unchanged.
fn homogeneous_pixel(camera: &Camera, p: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(camera.fx * (p.x + camera.skew * p.y) + camera.cx * p.z, camera.fy * p.y + camera.cy * p.z, p.z)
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

/// [`render_silhouette`] through a distorted lens: each shape is convex, so its image is taken
/// as the convex hull of the image of its outline: a tapered cylinder's two end caps (sampled at
/// [`CAP_POINTS`] points each from the grazing points), an ellipsoid's contour generator as seen
/// from the camera centre (the circle `u · c' = 1` on the unit sphere of the ellipsoid's own
/// coordinates, sampled at [`RIM_POINTS`] points). The hull is filled row by row at pixel
/// centres: one pass per shape, spans written as whole words.
///
/// The outlines are built in camera coordinates (the camera centre at the origin): each shape's
/// centre and axes are moved into the camera once, and every outline point is then the centre
/// plus a combination of two axes, without trigonometry. Each outline lives on the stack.
fn render_outlines(shapes: &PlacedShapes, camera: &Camera, mask: &mut Mask) {
    let to_camera = &camera.rotation;
    // Writes the pixels of `center + cos θ · a + sin θ · b` (camera coordinates) for the
    // unit-circle samples into `out`; false when one lies behind the camera.
    let outline = |center: Vector3<f64>, a: Vector3<f64>, b: Vector3<f64>, circle: &[(f64, f64)], out: &mut [Vector2<f64>]| -> bool {
        for (&(cos, sin), pixel) in circle.iter().zip(out) {
            let p = center + a * cos + b * sin;
            if p.z <= 1e-6 {
                return false;
            }
            *pixel = camera.project_camera_point(&p);
        }
        true
    };
    for shape in &shapes.shapes {
        // A shape reaching behind the camera is left out.
        match shape {
            Placed::Cylinder { start, end, major, minor, start_radii, end_radii } => {
                let caps = cylinder_caps(camera, start, end, major, minor, start_radii, end_radii);
                let mut outlines = [[Vector2::zeros(); CAP_POINTS]; 2];
                let in_front = caps.iter().zip(&mut outlines).all(|(cap, out)| outline(cap.center, cap.a, cap.b, &UNIT_CIRCLE_CAP, out));
                if in_front {
                    // The image of each cap is a convex polygon in order: sorting each by x is a
                    // merge of its two chains, and the two caps merge in turn.
                    let (near, far) = (x_sorted_convex(&outlines[0]), x_sorted_convex(&outlines[1]));
                    let mut points = [Vector2::zeros(); CYLINDER_POINTS];
                    merge_x_sorted(&near, &far, &mut points);
                    let mut hull = [Vector2::zeros(); 2 * CYLINDER_POINTS];
                    let corners = convex_hull(&mut points, &mut hull);
                    fill_convex(&hull[..corners], mask);
                }
            }
            Placed::Ellipsoid { center, rotation, semi_axes } => {
                // M maps the ellipsoid's unit sphere into the camera: x_cam = c + M u.
                let c = camera.to_camera(center);
                let rotation_to_camera = to_camera * rotation;
                // The camera centre (the origin) in the unit-sphere coordinates: −M⁻¹ c.
                let eye_unit = -(rotation_to_camera.transpose() * c).component_div(semi_axes);
                let distance_squared = eye_unit.norm_squared();
                // (A camera inside the ellipsoid sees no outline.)
                if distance_squared > 1.0 {
                    let axis = eye_unit / distance_squared.sqrt();
                    let rim_center = eye_unit / distance_squared;
                    let rim_radius = (1.0 - 1.0 / distance_squared).sqrt();
                    let helper = if axis.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
                    let u = axis.cross(&helper).normalize();
                    let v = axis.cross(&u);
                    let unit_to_camera = |w: Vector3<f64>| rotation_to_camera * w.component_mul(semi_axes);
                    // The rim's image is a convex polygon in order already.
                    let mut rim = [Vector2::zeros(); RIM_POINTS];
                    if outline(c + unit_to_camera(rim_center), unit_to_camera(u * rim_radius), unit_to_camera(v * rim_radius), &UNIT_CIRCLE_RIM, &mut rim) {
                        fill_convex(&rim, mask);
                    }
                }
            }
        }
    }
}

/// Indices of the vertices with the smallest and the largest `coordinate` (the first of ties).
fn extreme_vertices(polygon: &[Vector2<f64>], coordinate: impl Fn(&Vector2<f64>) -> f64) -> (usize, usize) {
    let (mut low, mut high) = (0, 0);
    for (i, p) in polygon.iter().enumerate() {
        if coordinate(p) < coordinate(&polygon[low]) {
            low = i;
        }
        if coordinate(p) > coordinate(&polygon[high]) {
            high = i;
        }
    }
    (low, high)
}

/// The vertices of a convex polygon (in cyclic order, either orientation) sorted by x: the two
/// chains from its leftmost to its rightmost vertex are each monotone in x, and merge.
fn x_sorted_convex<const N: usize>(polygon: &[Vector2<f64>; N]) -> [Vector2<f64>; N] {
    let (left, right) = extreme_vertices(polygon, |p| p.x);
    // The chain forwards from the leftmost vertex to the rightmost, and the one backwards (the
    // polygon rotated to start at the leftmost vertex, then read from its end).
    let mut rotated = [Vector2::zeros(); N];
    for (k, p) in rotated.iter_mut().enumerate() {
        *p = polygon[(left + k) % N];
    }
    let forward = (right + N - left) % N;
    let (ahead, behind) = rotated.split_at(forward + 1);
    let mut behind_reversed = [Vector2::zeros(); N];
    for (k, p) in behind.iter().rev().enumerate() {
        behind_reversed[k] = *p;
    }
    let mut out = [Vector2::zeros(); N];
    merge_x_sorted(ahead, &behind_reversed[..behind.len()], &mut out);
    out
}

/// Merges two runs sorted by x into `out` (their combined length; of equal x, `a`'s first).
fn merge_x_sorted(a: &[Vector2<f64>], b: &[Vector2<f64>], out: &mut [Vector2<f64>]) {
    let (mut i, mut j) = (0, 0);
    for slot in out.iter_mut() {
        let take_b = i == a.len() || (j < b.len() && a[i].x > b[j].x);
        *slot = if take_b {
            j += 1;
            b[j - 1]
        } else {
            i += 1;
            a[i - 1]
        };
    }
}

fn cross(o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// Andrew's monotone chain: the hull of `points` (sorted in place) into the start of `hull`
/// (twice as long as `points`: the upper chain is stacked on the lower one before it is
/// pruned), counter-clockwise; returns its number of vertices. The sort is
/// an insertion sort, linear on points sorted by x already (as the caps' are; it then only
/// orders exact ties in x by y).
fn convex_hull(points: &mut [Vector2<f64>], hull: &mut [Vector2<f64>]) -> usize {
    if points.len() < 3 {
        hull[..points.len()].copy_from_slice(points);
        return points.len();
    }
    for i in 1..points.len() {
        let mut j = i;
        while j > 0 && (points[j - 1].x > points[j].x || (points[j - 1].x == points[j].x && points[j - 1].y > points[j].y)) {
            points.swap(j - 1, j);
            j -= 1;
        }
    }
    let mut len = 0;
    for p in points.iter() {
        while len >= 2 && cross(&hull[len - 2], &hull[len - 1], p) <= 0.0 {
            len -= 1;
        }
        hull[len] = *p;
        len += 1;
    }
    let lower = len + 1;
    for p in points.iter().rev().skip(1) {
        while len >= lower && cross(&hull[len - 2], &hull[len - 1], p) <= 0.0 {
            len -= 1;
        }
        hull[len] = *p;
        len += 1;
    }
    len - 1
}

/// Sets every pixel whose centre lies inside the convex polygon (vertices in order): the two
/// chains from the top vertex to the bottom one are walked down the rows together.
fn fill_convex(polygon: &[Vector2<f64>], mask: &mut Mask) {
    let n = polygon.len();
    if n < 3 {
        return;
    }
    let (top, bottom) = extreme_vertices(polygon, |p| p.y);
    let first_row = polygon[top].y.ceil().max(0.0) as i64;
    let last_row = polygon[bottom].y.floor().min(mask.height() as f64 - 1.0) as i64;
    if first_row > last_row {
        return;
    }
    // Two chains walk down from the top vertex (forwards and backwards around the polygon);
    // each keeps its current edge's x at the row and its change per row.
    struct Chain {
        next: usize,
        step: usize,
        x: f64,
        dx: f64,
        edge_end_y: f64,
    }
    let mut chains = [Chain { next: top, step: 1, x: 0.0, dx: 0.0, edge_end_y: f64::NEG_INFINITY }, Chain { next: top, step: n - 1, x: 0.0, dx: 0.0, edge_end_y: f64::NEG_INFINITY }];
    mask.set_spans(first_row as u32..last_row as u32 + 1, |row| {
        let y = row as f64;
        let mut xs = [0.0; 2];
        for (c, chain) in chains.iter_mut().enumerate() {
            if chain.edge_end_y < y {
                // Advance to the edge that spans this row, and start it here.
                let wrap = |i: usize| if i >= n { i - n } else { i };
                let mut a = chain.next;
                let mut b = wrap(a + chain.step);
                while polygon[b].y < y && b != bottom {
                    a = b;
                    b = wrap(b + chain.step);
                }
                let (pa, pb) = (&polygon[a], &polygon[b]);
                let dy = pb.y - pa.y;
                chain.dx = if dy.abs() < 1e-12 { 0.0 } else { (pb.x - pa.x) / dy };
                chain.x = if dy.abs() < 1e-12 { pa.x } else { pa.x + (y - pa.y) * chain.dx };
                chain.edge_end_y = pb.y;
                chain.next = a;
            }
            xs[c] = chain.x;
            chain.x += chain.dx;
        }
        let (left, right) = if xs[0] < xs[1] { (xs[0], xs[1]) } else { (xs[1], xs[0]) };
        (left.ceil() as i64, right.floor() as i64 + 1)
    });
}

/// Whether a world point lies inside a visual shape placed by `rotation` and `origin`.
fn inside(shape: &VisualShape, rotation: &nalgebra::Matrix3<f64>, origin: &Vector3<f64>, p: &Vector3<f64>) -> bool {
    match shape {
        VisualShape::TaperedCylinder { start, end, start_radii, end_radii, major_direction } => {
            let (s, e) = (origin + rotation * start, origin + rotation * end);
            let length = (e - s).norm();
            let axis = (e - s) / length;
            let major = rotation * major_direction;
            let major = (major - axis * axis.dot(&major)).normalize();
            let minor = axis.cross(&major);
            let d = p - s;
            let t = d.dot(&axis) / length;
            if !(0.0..=1.0).contains(&t) {
                return false;
            }
            let (a, b) = (start_radii[0] + t * (end_radii[0] - start_radii[0]), start_radii[1] + t * (end_radii[1] - start_radii[1]));
            (d.dot(&major) / a).powi(2) + (d.dot(&minor) / b).powi(2) <= 1.0
        }
        VisualShape::Ellipsoid { center, semi_axes } => {
            let local = rotation.transpose() * (p - (origin + rotation * center));
            local.component_div(semi_axes).norm_squared() <= 1.0
        }
    }
}

/// A shape's bounding sphere in the world: centre and radius.
fn bounding_sphere(shape: &VisualShape, rotation: &nalgebra::Matrix3<f64>, origin: &Vector3<f64>) -> (Vector3<f64>, f64) {
    match shape {
        VisualShape::TaperedCylinder { start, end, start_radii, end_radii, .. } => {
            let radius = start_radii.iter().chain(end_radii).fold(0.0f64, |m, r| m.max(*r));
            (origin + rotation * (0.5 * (start + end)), 0.5 * (end - start).norm() + radius)
        }
        VisualShape::Ellipsoid { center, semi_axes } => (origin + rotation * center, semi_axes.max()),
    }
}

/// A reference silhouette by brute force, for tests of [`render_silhouette`]: for every pixel,
/// the ray through its centre is marched in steps of `step_m` through each shape's bounding
/// sphere and the pixel is set when a sample falls inside the shape.
pub fn reference_silhouette(figure: &Figure, frames: &Frames, camera: &Camera, step_m: f64) -> Mask {
    let mut mask = Mask::new(camera.width, camera.height);
    let eye = camera.center();
    let placed: Vec<_> = figure
        .visual_shapes()
        .iter()
        .map(|a| {
            let (r, o) = (frames.rotation[a.segment.index()], frames.origin[a.segment.index()]);
            let sphere = bounding_sphere(&a.shape, &r, &o);
            (&a.shape, r, o, sphere)
        })
        .collect();
    for y in 0..camera.height {
        for x in 0..camera.width {
            let ray = camera.ray(&Vector2::new(x as f64, y as f64));
            let hit = placed.iter().any(|(shape, r, o, (center, radius))| {
                let along = (center - eye).dot(&ray);
                let miss_squared = (center - eye).norm_squared() - along * along;
                if miss_squared > radius * radius || along <= 0.0 {
                    return false;
                }
                let half = (radius * radius - miss_squared).sqrt();
                let steps = (2.0 * half / step_m).ceil() as usize;
                (0..=steps).any(|k| inside(shape, r, o, &(eye + ray * (along - half + k as f64 * step_m))))
            });
            if hit {
                mask.set(x, y);
            }
        }
    }
    mask
}
