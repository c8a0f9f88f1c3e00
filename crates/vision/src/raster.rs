//! The figure's silhouette in a view: every visual shape of a pose projected into the camera and
//! filled into a bit-packed mask.
//!
//! Each shape is convex, so its image is the convex hull of the image of its outline: a tapered
//! elliptical cylinder's two end ellipses (sampled at [`CAP_POINTS`] points each, starting at
//! the two points where the view grazes the side, so that the limb's projected width is exact
//! and does not change when it twists about its axis), an
//! ellipsoid's contour generator as seen from the camera centre (the circle `u · c' = 1` on the
//! unit sphere of the ellipsoid's own coordinates, sampled at [`RIM_POINTS`] points). The hull is
//! filled row by row at pixel centres: one pass per shape, spans written as whole words.

use crate::camera::Camera;
use crate::mask::Mask;
use body::{Figure, Frames, VisualShape};
use nalgebra::{Vector2, Vector3};

/// Points per end cap of a tapered cylinder (even, so both grazing points are included). The
/// limb's width comes from the grazing points and is exact; between points the cap's end falls
/// short by at most 1 − cos(π/8) of its radius, 8 % (a fifth of a working pixel on a forearm
/// 3 m away). 8 instead of 10 points makes the likelihood a fifth faster.
pub const CAP_POINTS: usize = 8;
/// Points on the rim of an ellipsoid.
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

/// Fills `mask` (the camera's size) with the silhouette of the figure at `frames`. Nothing is
/// allocated: each outline lives on the stack.
///
/// The outlines are built in camera coordinates (the camera centre at the origin): each shape's
/// centre and axes are moved into the camera once, and every outline point is then the centre
/// plus a combination of two axes, without trigonometry.
pub fn render_silhouette(figure: &Figure, frames: &Frames, camera: &Camera, mask: &mut Mask) {
    mask.clear();
    let to_camera = &camera.rotation;
    let distorted = camera.dist.iter().any(|&k| k != 0.0);
    // Writes the pixels of `center + cos θ · a + sin θ · b` (camera coordinates) for the
    // unit-circle samples into `out`; false when one lies behind the camera.
    let outline = |center: Vector3<f64>, a: Vector3<f64>, b: Vector3<f64>, circle: &[(f64, f64)], out: &mut [Vector2<f64>]| -> bool {
        for (&(cos, sin), pixel) in circle.iter().zip(out) {
            let p = center + a * cos + b * sin;
            if p.z <= 1e-6 {
                return false;
            }
            *pixel = if distorted { camera.project_camera_point(&p) } else { camera.project_undistorted(&p) };
        }
        true
    };
    for attached in figure.visual_shapes() {
        let rotation = frames.rotation[attached.segment.index()];
        let origin = frames.origin[attached.segment.index()];
        // A shape reaching behind the camera is left out.
        match &attached.shape {
            VisualShape::TaperedCylinder { start, end, start_radii, end_radii, major_direction } => {
                let (s, e) = (origin + rotation * start, origin + rotation * end);
                let axis = (e - s).normalize();
                let major = rotation * major_direction;
                let major = (major - axis * axis.dot(&major)).normalize();
                let minor = axis.cross(&major);
                let (major, minor) = (to_camera * major, to_camera * minor);
                let mut caps = [[Vector2::zeros(); CAP_POINTS]; 2];
                let in_front = [(s, start_radii), (e, end_radii)].into_iter().zip(&mut caps).all(|((center, radii), cap)| {
                    let center = camera.to_camera(&center);
                    // The side's normal (b cos φ, a sin φ) is square to the view (the centre, in
                    // camera coordinates) at φ0 and φ0 + π: (cos φ0, sin φ0) ∝ (a v·minor, −b v·major).
                    let (cos_phase, sin_phase) = (radii[0] * center.dot(&minor), -radii[1] * center.dot(&major));
                    let norm = (cos_phase * cos_phase + sin_phase * sin_phase).sqrt();
                    let (cos_phase, sin_phase) = if norm > 0.0 { (cos_phase / norm, sin_phase / norm) } else { (1.0, 0.0) };
                    let (major, minor) = (major * radii[0], minor * radii[1]);
                    // The cap's points from the grazing direction: rotate the axes by φ0.
                    let a = major * cos_phase + minor * sin_phase;
                    let b = minor * cos_phase - major * sin_phase;
                    outline(center, a, b, &UNIT_CIRCLE_CAP, cap)
                });
                if in_front {
                    // The image of each cap is a convex polygon in order: sorting each by x is a
                    // merge of its two chains, and the two caps merge in turn.
                    let (near, far) = (x_sorted_convex(&caps[0]), x_sorted_convex(&caps[1]));
                    let mut points = [Vector2::zeros(); CYLINDER_POINTS];
                    merge_x_sorted(&near, &far, &mut points);
                    let mut hull = [Vector2::zeros(); 2 * CYLINDER_POINTS];
                    let corners = convex_hull(&mut points, &mut hull);
                    fill_convex(&hull[..corners], mask);
                }
            }
            VisualShape::Ellipsoid { center, semi_axes } => {
                // M maps the ellipsoid's unit sphere into the camera: x_cam = c + M u.
                let c = camera.to_camera(&(origin + rotation * center));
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
