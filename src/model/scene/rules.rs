//! What every value of a scene must be, once: each rule is a test and the words for what it
//! expects. The TOML parser applies them where it reads a key (and so names the line), and
//! `Scene::check` applies the same rules to a scene however it was made, so a scene built
//! in code gets the errors a scene file gets.

use glam::DVec3;

/// One check: what the value must be, in words (`expected ...`), and the test.
#[derive(Clone, Copy)]
pub struct Rule<T> {
    pub expected: &'static str,
    pub ok: fn(T) -> bool,
}

/// The largest magnitude of any number in a scene. The GPU computes in f32: with every input
/// at most 1e18, a product of two (a material coefficient and a light's colour) stays finite,
/// so no term can be infinite when it is multiplied by zero (which would give NaN).
pub const MAX_MAGNITUDE: f64 = 1e18;

/// The most segments or rings of a procedural shape: 16384^2 quads is already 2^29 triangles.
pub const MAX_TESSELLATION: u32 = 16384;

/// The widest spot cone that casts shadows: one perspective shadow map covers it (a wider
/// cone would need a cube map).
pub const MAX_SHADOW_CUTOFF: f64 = 80.0;

/// Why a number is not a scene number (NaN, infinite, beyond +-1e18), if it is not.
pub fn number_problem(value: f64) -> Option<String> {
    if !value.is_finite() {
        Some(format!("expected a finite number, found {value}"))
    } else if value.abs() > MAX_MAGNITUDE {
        Some(format!("expected a number within +-1e18, found {value:e}"))
    } else {
        None
    }
}

pub fn non_negative(v: DVec3) -> bool {
    v.min_element() >= 0.0
}

pub const ANY_VECTOR: Rule<DVec3> = Rule { expected: "3 numbers", ok: |_| true };
pub const ANGLES: Rule<DVec3> = Rule { expected: "3 angles in degrees", ok: |_| true };
pub const COLOUR: Rule<DVec3> =
    Rule { expected: "a colour of 3 numbers, none negative", ok: non_negative };
pub const NON_ZERO_VECTOR: Rule<DVec3> = Rule {
    expected: "a non-zero vector",
    ok: |v| v.length_squared() > 0.0 && v.length_squared().is_finite(),
};
pub const FIELD_OF_VIEW: Rule<f64> = Rule {
    expected: "an angle in degrees strictly between 0 and 180",
    ok: |v| v > 0.0 && v < 180.0,
};
pub const NEAR: Rule<f64> = Rule { expected: "a distance greater than 0", ok: |v| v > 0.0 };
pub const ANGLE_0_180: Rule<f64> =
    Rule { expected: "an angle in degrees in 0..=180", ok: |v| (0.0..=180.0).contains(&v) };
pub const AT_LEAST_0: Rule<f64> = Rule { expected: "a number of at least 0", ok: |v| v >= 0.0 };
pub const ATTENUATION: Rule<DVec3> = Rule {
    expected: "[a, b, c], none negative and not all zero",
    ok: |v| non_negative(v) && v.max_element() > 0.0,
};
pub const LENGTH: Rule<f64> = Rule { expected: "a length greater than 0", ok: |v| v > 0.0 };
pub const SAMPLES: Rule<u32> =
    Rule { expected: "1, 2, 4 or 8", ok: |v| matches!(v, 1 | 2 | 4 | 8) };

/// "a distance greater than camera.near": depends on the near plane.
pub fn far_ok(far: f64, near: f64) -> bool {
    far > near
}
pub const FAR_EXPECTED: &str = "a distance greater than camera.near";

/// "a length greater than 0 and less than major_radius".
pub fn minor_radius_ok(minor: f64, major: f64) -> bool {
    minor > 0.0 && minor < major
}
pub const MINOR_RADIUS_EXPECTED: &str = "a length greater than 0 and less than major_radius";

/// A whole number in min..=max, in words.
pub fn count_expected(min: u32, max: u32) -> String {
    format!("a whole number in {min}..={max}")
}

/// The (min, max) of each count key.
pub const OUTPUT_SIZE: (u32, u32) = (1, u32::MAX);
pub const SHADOW_MAP_SIZE: (u32, u32) = (16, u32::MAX);
/// A texture of `MAX_TEXTURE_SIDE` (16384) texels a side has 15 levels.
pub const MIP_LEVELS: (u32, u32) = (1, 15);
pub const SEGMENTS: (u32, u32) = (3, MAX_TESSELLATION);
pub const SPHERE_RINGS: (u32, u32) = (2, MAX_TESSELLATION);
pub const TORUS_RINGS: (u32, u32) = (3, MAX_TESSELLATION);
pub const SUBDIVISIONS: (u32, u32) = (1, MAX_TESSELLATION);

pub const SCALE_ZERO: &str = "no component may be 0 (the normal matrix would not exist)";
pub const PLANE_SIZE: &str = "expected one length or [x, z], each greater than 0";
pub const CUBE_SIZE: &str = "expected one edge length greater than 0";
pub const EYE_IS_TARGET: &str = "must differ from camera.eye";
pub const UP_PARALLEL: &str = "must not be parallel to the view direction (target - eye)";
pub const ANALYTIC_MESH: &str =
    "\"analytic\" needs a procedural `shape`; a mesh has auto, flat or smooth";

/// Whether `up` is parallel to the view direction.
pub fn up_parallel(eye: DVec3, target: DVec3, up: DVec3) -> bool {
    (target - eye).normalize().cross(up.normalize()).length_squared() < 1e-12
}

/// The message for a shadowed spot wider than one map covers.
pub fn wide_shadowed_spot(cutoff: f64) -> String {
    format!(
        "a spot's shadow map covers cutoffs up to {MAX_SHADOW_CUTOFF} degrees; this one's is {cutoff}"
    )
}

/// The message for a shape with more triangles than allowed.
pub fn too_many_triangles(triangles: u64) -> String {
    format!(
        "this tessellation makes {triangles} triangles; at most {} are allowed",
        super::MAX_SHAPE_TRIANGLES
    )
}
