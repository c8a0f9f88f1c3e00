//! The known static scene (the paper's G): a ground plane and boxes. Scenes come from JSON files
//! or from the built-ins `flat`, `stairs` and `ledge`, usable by name wherever a scene is asked
//! for: `stairs` or `stairs:COUNT:RISE_M:RUN_M` (default 4 steps of 0.17 m by 0.30 m, starting
//! 1 m ahead of the origin along +x), `ledge` or `ledge:HEIGHT_M` (default 0.5 m: a platform
//! covering x < 0, its edge at x = 0, the ground below it).
//!
//! JSON: `{"ground": {"height_m": 0.0, "friction": 1.0}, "boxes": [{"center_m": [x, y, z],
//! "half_extents_m": [hx, hy, hz], "yaw_rad": 0.0, "friction": 1.0}]}`, metres, world z up.

use body::bounds;
use body::quote::excerpt;
use crate::PhysicsError;
use nalgebra::{Rotation3, Vector3};
use std::path::Path;

/// Default Coulomb friction coefficient of the scene (rubber soles on a floor).
pub const DEFAULT_FRICTION: f64 = 1.0;

/// Highest friction coefficient of a surface.
pub const MAX_FRICTION: f64 = 100.0;

/// The ground plane.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ground {
    /// Height of the plane, m.
    #[serde(default)]
    pub height_m: f64,
    /// Coulomb friction coefficient.
    #[serde(default = "default_friction")]
    pub friction: f64,
}

/// A static box.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneBox {
    /// Centre, m.
    pub center_m: [f64; 3],
    /// Half extents along the box's own axes, m.
    pub half_extents_m: [f64; 3],
    /// Rotation about the vertical axis, rad.
    #[serde(default)]
    pub yaw_rad: f64,
    /// Coulomb friction coefficient.
    #[serde(default = "default_friction")]
    pub friction: f64,
}

fn default_friction() -> f64 {
    DEFAULT_FRICTION
}

/// A scene: the ground and boxes.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The ground plane.
    pub ground: Ground,
    /// Static boxes (steps, platforms, obstacles).
    #[serde(default)]
    pub boxes: Vec<SceneBox>,
}

impl Default for Scene {
    fn default() -> Self {
        Scene::flat()
    }
}

impl SceneBox {
    /// Whether the vertical line through (x, y) crosses the box's top.
    fn covers(&self, x: f64, y: f64) -> bool {
        let local = Rotation3::from_axis_angle(&Vector3::z_axis(), -self.yaw_rad)
            * Vector3::new(x - self.center_m[0], y - self.center_m[1], 0.0);
        local.x.abs() <= self.half_extents_m[0] && local.y.abs() <= self.half_extents_m[1]
    }

    /// Height of the box's top, m.
    pub fn top_m(&self) -> f64 {
        self.center_m[2] + self.half_extents_m[2]
    }
}

impl Scene {
    /// Flat ground at z = 0.
    pub fn flat() -> Self {
        Scene { ground: Ground { height_m: 0.0, friction: DEFAULT_FRICTION }, boxes: Vec::new() }
    }

    /// A flight of `count` steps going up along +x from x = `start_x_m`, each `rise_m` high and
    /// `run_m` deep, 2 m wide, with a 1 m landing at the top.
    pub fn stairs(count: usize, rise_m: f64, run_m: f64, start_x_m: f64) -> Self {
        let boxes = (0..count)
            .map(|i| {
                let top = (i + 1) as f64 * rise_m;
                let depth = if i + 1 == count { run_m + 1.0 } else { run_m };
                SceneBox {
                    center_m: [start_x_m + i as f64 * run_m + 0.5 * depth, 0.0, 0.5 * top],
                    half_extents_m: [0.5 * depth, 1.0, 0.5 * top],
                    yaw_rad: 0.0,
                    friction: DEFAULT_FRICTION,
                }
            })
            .collect();
        Scene { ground: Ground { height_m: 0.0, friction: DEFAULT_FRICTION }, boxes }
    }

    /// A platform `height_m` high covering −3 m < x < 0 (4 m wide), over flat ground.
    pub fn ledge(height_m: f64) -> Self {
        Scene {
            ground: Ground { height_m: 0.0, friction: DEFAULT_FRICTION },
            boxes: vec![SceneBox {
                center_m: [-1.5, 0.0, 0.5 * height_m],
                half_extents_m: [1.5, 2.0, 0.5 * height_m],
                yaw_rad: 0.0,
                friction: DEFAULT_FRICTION,
            }],
        }
    }

    /// A built-in scene by name (`flat`, `stairs[:COUNT:RISE:RUN:START_X]`, `ledge[:HEIGHT]`), or a JSON
    /// scene file.
    pub fn resolve(name_or_path: &str) -> Result<Self, PhysicsError> {
        let mut parts = name_or_path.split(':');
        let name = parts.next().unwrap_or_default();
        let numbers: Vec<&str> = parts.collect();
        let parse = |index: usize, default: f64, what: &str| -> Result<f64, PhysicsError> {
            match numbers.get(index) {
                None => Ok(default),
                Some(text) => text.parse::<f64>().ok().filter(|v| v.is_finite() && *v > 0.0).ok_or_else(|| {
                    PhysicsError::Scene(format!("scene `{}`: {what} `{}` is not a positive number", excerpt(name_or_path), excerpt(text)))
                }),
            }
        };
        let scene = match name {
            "flat" if numbers.is_empty() => Scene::flat(),
            "stairs" if numbers.len() <= 4 => {
                let count = parse(0, 4.0, "step count")?;
                if count.fract() != 0.0 || count > 100.0 {
                    return Err(PhysicsError::Scene(format!("scene `{}`: step count must be a whole number up to 100", excerpt(name_or_path))));
                }
                let start_x = match numbers.get(3) {
                    None => 1.0,
                    Some(text) => text.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| PhysicsError::Scene(format!("scene `{}`: start `{}` is not a number", excerpt(name_or_path), excerpt(text))))?,
                };
                Scene::stairs(count as usize, parse(1, 0.17, "rise")?, parse(2, 0.30, "run")?, start_x)
            }
            "ledge" if numbers.len() <= 1 => Scene::ledge(parse(0, 0.5, "height")?),
            _ => return Scene::load(Path::new(name_or_path)),
        };
        scene.validate().map_err(|e| PhysicsError::Scene(format!("scene `{}`: {e}", excerpt(name_or_path))))?;
        Ok(scene)
    }

    /// Reads a JSON scene file; errors name the file and the field.
    pub fn load(path: &Path) -> Result<Self, PhysicsError> {
        let text = body::bounds::read_text(path).map_err(|e| {
            PhysicsError::Scene(format!(
                "{}: {e} (a scene is `flat`, `stairs[:COUNT:RISE:RUN]`, `ledge[:HEIGHT]` or a JSON file)",
                path.display()
            ))
        })?;
        let value: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| PhysicsError::Scene(format!("{}: {}", path.display(), body::quote::json_error(&e))))?;
        Scene::from_value(value, &path.display().to_string())
    }

    /// A scene from its JSON value, checked as a scene file is; `source` names it in errors
    /// (a file, or a file's field).
    pub fn from_value(value: serde_json::Value, source: &str) -> Result<Self, PhysicsError> {
        let scene: Scene = serde_path_to_error::deserialize(value).map_err(|e| {
            PhysicsError::Scene(format!("{source}: field `{}`: {}", body::quote::excerpt(&e.path().to_string()), body::quote::json_error(e.inner())))
        })?;
        scene.validate().map_err(|e| PhysicsError::Scene(format!("{source}: {e}")))?;
        Ok(scene)
    }

    /// Checks every value against the bounds of [`body::bounds`]: coordinates of magnitude at
    /// most [`bounds::MAX_SCENE_M`], box half extents from [`bounds::MIN_BOX_HALF_EXTENT_M`],
    /// friction from 0 to [`MAX_FRICTION`], at most [`bounds::MAX_SCENE_BOXES`] boxes.
    fn validate(&self) -> Result<(), String> {
        let coordinate = |v: f64| v.abs() <= bounds::MAX_SCENE_M;
        let friction = |f: f64| (0.0..=MAX_FRICTION).contains(&f);
        if !coordinate(self.ground.height_m) || !friction(self.ground.friction) {
            return Err(format!("field `ground`: height must be a number of magnitude at most {} m and friction from 0 to {MAX_FRICTION}", bounds::MAX_SCENE_M));
        }
        bounds::count("boxes", self.boxes.len(), 0, bounds::MAX_SCENE_BOXES).map_err(|e| e.to_string())?;
        for (i, b) in self.boxes.iter().enumerate() {
            let sized = b.center_m.iter().chain(&b.half_extents_m).all(|&v| coordinate(v)) && b.yaw_rad.abs() <= bounds::MAX_SCENE_M;
            if !sized || b.half_extents_m.iter().any(|&h| h < bounds::MIN_BOX_HALF_EXTENT_M) || !friction(b.friction) {
                return Err(format!(
                    "field `boxes[{i}]`: needs a centre and yaw of magnitude at most {} m, half extents from {} m and friction from 0 to {MAX_FRICTION}",
                    bounds::MAX_SCENE_M,
                    bounds::MIN_BOX_HALF_EXTENT_M
                ));
            }
        }
        Ok(())
    }

    /// Height of the highest supporting surface under (x, y): the ground or a box top, m.
    pub fn support_height_m(&self, x: f64, y: f64) -> f64 {
        self.boxes.iter().filter(|b| b.covers(x, y)).map(SceneBox::top_m).fold(self.ground.height_m, f64::max)
    }

    /// The ground a figure in pose `q` walks on: the lower of the surfaces under the middles of
    /// its two soles, m. On level ground the ground's height; with one foot up a step, the
    /// surface under the other.
    pub fn ground_under_feet_m(&self, figure: &body::Figure, q: &body::Q) -> f64 {
        if self.boxes.is_empty() {
            return self.ground.height_m;
        }
        let markers = figure.marker_positions(q);
        body::markers::SOLES
            .iter()
            .map(|&[toe, heel]| {
                let middle = 0.5 * (markers[toe] + markers[heel]);
                self.support_height_m(middle.x, middle.y)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// `figure` standing still in its zero pose on the surface under (x, y), facing +x.
    pub fn standing_pose(&self, figure: &body::Figure, x: f64, y: f64) -> body::Q {
        let mut q = figure.neutral_pose();
        q[0] = x;
        q[1] = y;
        q[2] += self.support_height_m(x, y);
        q
    }

    /// The scene as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_ins_by_name() {
        assert_eq!(Scene::resolve("flat").unwrap(), Scene::flat());
        let stairs = Scene::resolve("stairs:3:0.2:0.25").unwrap();
        assert_eq!(stairs.boxes.len(), 3);
        assert!((stairs.support_height_m(1.1, 0.0) - 0.2).abs() < 1e-12);
        assert!((stairs.support_height_m(1.6, 0.0) - 0.6).abs() < 1e-12);
        assert_eq!(stairs.support_height_m(0.5, 0.0), 0.0);
        let figure = body::Figure::default();
        let on_second_step = stairs.standing_pose(&figure, 1.3, 0.0);
        assert!((stairs.ground_under_feet_m(&figure, &on_second_step) - 0.4).abs() < 1e-12);
        assert_eq!(Scene::flat().ground_under_feet_m(&figure, &on_second_step), 0.0);
        let shifted = Scene::resolve("stairs:3:0.2:0.25:-0.5").unwrap();
        assert!((shifted.support_height_m(-0.4, 0.0) - 0.2).abs() < 1e-12);
        assert_eq!(shifted.support_height_m(-0.6, 0.0), 0.0);
        assert!(Scene::resolve("stairs:3:0.2:0.25:x").is_err());
        let ledge = Scene::resolve("ledge:0.8").unwrap();
        assert!((ledge.support_height_m(-0.1, 0.0) - 0.8).abs() < 1e-12);
        assert_eq!(ledge.support_height_m(0.1, 0.0), 0.0);
        assert!(Scene::resolve("ledge:-1").is_err());
        assert!(Scene::resolve("stairs:2.5").is_err());
        let err = Scene::resolve("/no/such/scene.json").unwrap_err().to_string();
        assert!(err.contains("/no/such/scene.json"), "{err}");
    }

    #[test]
    fn json_round_trip_and_field_errors() {
        let scene = Scene::stairs(2, 0.15, 0.3, 1.0);
        let back: Scene = serde_json::from_str(&scene.to_json()).unwrap();
        assert_eq!(back, scene);
        let dir = std::env::temp_dir().join(format!("dynatrack-scene-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("bad.json");
        std::fs::write(&path, r#"{"ground": {"height_m": 0}, "boxes": [{"center_m": [0, 0], "half_extents_m": [1, 1, 1]}]}"#).unwrap();
        let err = Scene::load(&path).unwrap_err().to_string();
        assert!(err.contains("boxes[0].center_m"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
