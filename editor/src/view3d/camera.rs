//! The orbit camera: a target point, a distance and two angles, y up.
//!
//! `eye = target + distance · (cos p · sin y, sin p, cos p · cos y)` for yaw `y` and pitch `p`.
//! The view is right-handed looking at the target; the projection is glam's right-handed
//! `directx` one (y up, depth 0 at the near plane and 1 at the far plane, as wgpu wants). Pitch stays inside
//! ±[`MAX_PITCH`] so the view never flips over the pole; the distance stays inside
//! `[min_distance, max_distance]`, which [`OrbitCamera::frame`] sets from the object's size.
//!
//! Near and far planes follow the distance (`near = distance / 200`, `far = distance · 1000`):
//! whatever the zoom, an object about the size of the distance lies between them, and a
//! `Depth32Float` buffer keeps enough precision over that ratio.

use glam::camera::rh;
use glam::{Mat4, Vec3};

/// Largest pitch, a little under 90° so that `look_at` keeps a well-defined up vector.
pub const MAX_PITCH: f32 = 1.55;

/// Radians of orbit per point dragged.
const ORBIT_RAD_PER_POINT: f32 = 0.01;

/// An axis-aligned box, the bounds of a mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    /// The bounds of the finite points among `points`; `None` when there are none.
    pub fn from_points(points: &[[f32; 3]]) -> Option<Self> {
        let mut finite = points
            .iter()
            .map(|&p| Vec3::from(p))
            .filter(|p| p.is_finite());
        let first = finite.next()?;
        let (min, max) = finite.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p)));
        Some(Aabb { min, max })
    }

    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Half the diagonal: the radius of the sphere around the box.
    pub fn radius(&self) -> f32 {
        (self.max - self.min).length() * 0.5
    }

    /// The eight corners.
    pub fn corners(&self) -> [Vec3; 8] {
        let (a, b) = (self.min, self.max);
        [
            Vec3::new(a.x, a.y, a.z),
            Vec3::new(b.x, a.y, a.z),
            Vec3::new(a.x, b.y, a.z),
            Vec3::new(b.x, b.y, a.z),
            Vec3::new(a.x, a.y, b.z),
            Vec3::new(b.x, a.y, b.z),
            Vec3::new(a.x, b.y, b.z),
            Vec3::new(b.x, b.y, b.z),
        ]
    }
}

/// An orbit/pan/zoom camera around a target point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    pub target: Vec3,
    /// Distance from the eye to the target, in world units.
    pub distance: f32,
    /// Rotation around +y, radians; 0 looks along −z (the eye sits on +z).
    pub yaw: f32,
    /// Elevation of the eye above the target's horizontal plane, radians.
    pub pitch: f32,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    pub min_distance: f32,
    pub max_distance: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        OrbitCamera {
            target: Vec3::ZERO,
            distance: 3.0,
            yaw: 0.6,
            pitch: 0.45,
            fov_y: 40f32.to_radians(),
            min_distance: 1e-3,
            max_distance: 1e4,
        }
    }
}

impl OrbitCamera {
    /// Unit vector from the target toward the eye.
    pub fn back(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        Vec3::new(cp * sy, sp, cp * cy)
    }

    pub fn eye(&self) -> Vec3 {
        self.target + self.distance * self.back()
    }

    /// The camera's right and up axes in world space (unit, orthogonal to the view direction).
    pub fn right_up(&self) -> (Vec3, Vec3) {
        let back = self.back();
        let right = Vec3::Y.cross(back).normalize_or(Vec3::X);
        (right, back.cross(right))
    }

    pub fn view(&self) -> Mat4 {
        rh::view::look_at_mat4(self.eye(), self.target, Vec3::Y)
    }

    /// Near and far plane distances (see the module doc).
    pub fn near_far(&self) -> (f32, f32) {
        (self.distance / 200.0, self.distance * 1000.0)
    }

    /// The perspective projection for a viewport of `aspect` = width / height.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        let (near, far) = self.near_far();
        // wgpu's NDC: y up, depth in [0, 1], the "directx" convention.
        rh::proj::directx::perspective(self.fov_y, aspect.max(1e-3), near, far)
    }

    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }

    /// Orbits by a drag of `(dx, dy)` points: right turns the object right, down tilts it toward
    /// the viewer. The distance and the target do not change.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw = (self.yaw - dx * ORBIT_RAD_PER_POINT).rem_euclid(core::f32::consts::TAU);
        self.pitch = (self.pitch + dy * ORBIT_RAD_PER_POINT).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Pans by a drag of `(dx, dy)` points in a viewport `height` points high, so that the point
    /// under the cursor at the target's depth stays under the cursor.
    pub fn pan(&mut self, dx: f32, dy: f32, height: f32) {
        let world_per_point = 2.0 * self.distance * (self.fov_y * 0.5).tan() / height.max(1.0);
        let (right, up) = self.right_up();
        self.target += (-dx * right + dy * up) * world_per_point;
    }

    /// Zooms by `factor` (> 1 moves closer), clamped to the distance limits.
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance / factor).clamp(self.min_distance, self.max_distance);
        }
    }

    /// Zooms by `factor` toward the point under the cursor, `(dx, dy)` points from the centre of
    /// a viewport `height` points high: that point, taken at the target's depth, stays under the
    /// cursor (the target moves toward it by the fraction of the distance the zoom removes).
    pub fn zoom_at(&mut self, factor: f32, dx: f32, dy: f32, height: f32) {
        let before = self.distance;
        self.zoom(factor);
        let world_per_point = 2.0 * before * (self.fov_y * 0.5).tan() / height.max(1.0);
        let (right, up) = self.right_up();
        let offset = (dx * right - dy * up) * world_per_point;
        self.target += offset * (1.0 - self.distance / before);
    }

    /// Aims at the centre of `bounds` from the current direction, at the distance where the
    /// box's bounding sphere fits the narrower field of view with a 10 % margin, and sets the
    /// zoom limits to 1/100 and 100 times that distance.
    pub fn frame(&mut self, bounds: &Aabb, aspect: f32) {
        let radius = bounds.radius().max(1e-4);
        let half_y = self.fov_y * 0.5;
        let half_x = (half_y.tan() * aspect.max(1e-3)).atan();
        let half = half_y.min(half_x);
        let distance = 1.1 * radius / half.sin();
        self.target = bounds.center();
        self.distance = distance;
        self.min_distance = distance * 0.01;
        self.max_distance = distance * 100.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> Aabb {
        Aabb {
            min: Vec3::new(-0.5, 0.0, 2.0),
            max: Vec3::new(1.5, 0.25, 3.0),
        }
    }

    /// Clip-space → NDC of `p`.
    fn ndc(cam: &OrbitCamera, aspect: f32, p: Vec3) -> Vec3 {
        let c = cam.view_projection(aspect) * p.extend(1.0);
        assert!(c.w > 0.0, "{p} is behind the eye");
        c.truncate() / c.w
    }

    #[test]
    fn framing_puts_every_corner_in_view() {
        for aspect in [0.3, 1.0, 2.5] {
            for (yaw, pitch) in [(0.0, 0.0), (0.6, 0.45), (2.0, -1.2), (4.0, MAX_PITCH)] {
                let mut cam = OrbitCamera {
                    yaw,
                    pitch,
                    ..Default::default()
                };
                cam.frame(&unit_box(), aspect);
                for corner in unit_box().corners() {
                    let p = ndc(&cam, aspect, corner);
                    assert!(p.x.abs() <= 1.0 && p.y.abs() <= 1.0, "{corner} → {p}");
                    assert!((0.0..=1.0).contains(&p.z), "{corner} depth {}", p.z);
                }
                let centre = ndc(&cam, aspect, unit_box().center());
                assert!(centre.truncate().length() < 1e-4, "centre at {centre}");
            }
        }
    }

    #[test]
    fn framing_is_tight() {
        // The box fills a good part of the view: not framed from miles away.
        let mut cam = OrbitCamera::default();
        cam.frame(&unit_box(), 1.0);
        let extent = unit_box()
            .corners()
            .iter()
            .map(|&c| ndc(&cam, 1.0, c).truncate().abs().max_element())
            .fold(0.0, f32::max);
        assert!(extent > 0.5, "largest corner at {extent}");
    }

    #[test]
    fn orbit_keeps_target_and_distance() {
        let mut cam = OrbitCamera::default();
        cam.frame(&unit_box(), 1.5);
        let (target, distance) = (cam.target, cam.distance);
        let eye = cam.eye();
        cam.orbit(120.0, -35.0);
        assert_eq!(cam.target, target);
        assert!(((cam.eye() - target).length() - distance).abs() < 1e-4 * distance);
        assert!((cam.eye() - eye).length() > 0.1 * distance, "the eye moved");
    }

    #[test]
    fn pitch_is_clamped() {
        let mut cam = OrbitCamera::default();
        cam.orbit(0.0, 1e6);
        assert_eq!(cam.pitch, MAX_PITCH);
        cam.orbit(0.0, -1e6);
        assert_eq!(cam.pitch, -MAX_PITCH);
        assert!(cam.view().is_finite());
    }

    #[test]
    fn pan_moves_the_target_across_the_view() {
        let mut cam = OrbitCamera::default();
        let before = cam;
        cam.pan(10.0, -4.0, 300.0);
        let moved = cam.target - before.target;
        assert!(moved.length() > 0.0);
        assert!(
            moved.dot(before.back()).abs() < 1e-5,
            "pan stays in the view plane"
        );
        assert_eq!(cam.distance, before.distance);
        // Dragging right moves the scene right: the target ends up left of where it was.
        let (right, _) = before.right_up();
        assert!(moved.dot(right) < 0.0);
    }

    #[test]
    fn pan_follows_the_cursor() {
        // A point at the target's depth dragged by 30 of 300 points moves 0.2 in NDC.
        let mut cam = OrbitCamera::default();
        let p = cam.target;
        cam.pan(30.0, 0.0, 300.0);
        let x = ndc(&cam, 1.0, p).x;
        assert!((x - 0.2).abs() < 1e-4, "moved to {x}");
    }

    #[test]
    fn zoom_is_clamped_and_ignores_nonsense() {
        let mut cam = OrbitCamera::default();
        cam.frame(&unit_box(), 1.0);
        let d = cam.distance;
        cam.zoom(2.0);
        assert!((cam.distance - d / 2.0).abs() < 1e-6);
        cam.zoom(1e9);
        assert_eq!(cam.distance, cam.min_distance);
        cam.zoom(1e-9);
        assert_eq!(cam.distance, cam.max_distance);
        for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            cam.zoom(bad);
            assert_eq!(cam.distance, cam.max_distance);
        }
    }

    #[test]
    fn zoom_at_keeps_the_point_under_the_cursor() {
        let mut cam = OrbitCamera::default();
        cam.frame(&unit_box(), 1.0);
        // The point 60 points right and 30 up of the centre of a 300-point view, at the target's
        // depth, sits at NDC (0.4, 0.2).
        let (right, up) = cam.right_up();
        let wpp = 2.0 * cam.distance * (cam.fov_y * 0.5).tan() / 300.0;
        let p = cam.target + (60.0 * right + 30.0 * up) * wpp;
        let before = ndc(&cam, 1.0, p);
        assert!(
            (before.x - 0.4).abs() < 1e-4 && (before.y - 0.2).abs() < 1e-4,
            "{before}"
        );
        let d = cam.distance;
        cam.zoom_at(1.5, 60.0, -30.0, 300.0);
        assert!((cam.distance - d / 1.5).abs() < 1e-5);
        let after = ndc(&cam, 1.0, p);
        assert!(
            (after.truncate() - before.truncate()).length() < 1e-4,
            "{before} → {after}"
        );
        // At the centre it is a plain zoom.
        let target = cam.target;
        cam.zoom_at(2.0, 0.0, 0.0, 300.0);
        assert!((cam.target - target).length() < 1e-6);
    }

    #[test]
    fn right_up_are_orthonormal() {
        let mut cam = OrbitCamera::default();
        for _ in 0..20 {
            cam.orbit(37.0, 11.0);
            let (r, u) = cam.right_up();
            let b = cam.back();
            assert!((r.length() - 1.0).abs() < 1e-5 && (u.length() - 1.0).abs() < 1e-5);
            assert!(r.dot(u).abs() < 1e-5 && r.dot(b).abs() < 1e-5 && u.dot(b).abs() < 1e-5);
            assert!(u.y >= 0.0, "up stays up");
        }
    }

    #[test]
    fn bounds_skip_non_finite_points() {
        let b =
            Aabb::from_points(&[[f32::NAN, 0.0, 0.0], [1.0, 2.0, 3.0], [-1.0, 0.0, 5.0]]).unwrap();
        assert_eq!(b.min, Vec3::new(-1.0, 0.0, 3.0));
        assert_eq!(b.max, Vec3::new(1.0, 2.0, 5.0));
        assert_eq!(Aabb::from_points(&[]), None);
        assert_eq!(Aabb::from_points(&[[f32::INFINITY; 3]]), None);
    }
}
