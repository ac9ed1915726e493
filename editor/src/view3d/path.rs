//! A scene's camera path as lines over a 3D picture: where the camera flies and its keys.

use grotto_render::Overlay;
use grotto_runtime::scene::Camera;

/// One scene's camera path as the viewers show it: the camera's positions every 1/20 s, and its
/// key points. The Scene tab draws it over the free camera's view, the 3D tab over a mesh the
/// scene places.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PathLines {
    pub points: Vec<[f32; 3]>,
    pub keys: Vec<[f32; 3]>,
}

impl PathLines {
    pub fn of(camera: &Camera, duration: f32) -> PathLines {
        let steps = ((duration.max(0.0) * 20.0) as usize).clamp(1, 20_000);
        let points = (0..=steps)
            .map(|i| camera.at(duration * i as f32 / steps as f32).position)
            .collect();
        let keys = match camera {
            Camera::Path(keys) => keys.iter().map(|k| k.position).collect(),
            _ => Vec::new(),
        };
        PathLines { points, keys }
    }

    /// The path with every point moved by `m` (into a mesh's own coordinates).
    pub fn transformed(&self, m: glam::Mat4) -> PathLines {
        let t = |p: &[f32; 3]| m.transform_point3(glam::Vec3::from(*p)).to_array();
        PathLines {
            points: self.points.iter().map(t).collect(),
            keys: self.keys.iter().map(t).collect(),
        }
    }

    /// Writes the path (yellow), its keys (orange crosses) and, if given, where the path's camera
    /// is now (white) into `overlay`; a cross at `p` is `radius(p)` long each way.
    pub fn draw(
        &self,
        overlay: &mut Overlay,
        now: Option<[f32; 3]>,
        radius: impl Fn([f32; 3]) -> f32,
    ) {
        const PATH: [f32; 4] = [0.95, 0.8, 0.2, 1.0];
        const KEY: [f32; 4] = [1.0, 0.45, 0.1, 1.0];
        const NOW: [f32; 4] = [1.0, 1.0, 1.0, 1.0];
        for pair in self.points.windows(2) {
            overlay.line(pair[0], pair[1], PATH);
        }
        let mut cross = |p: [f32; 3], colour: [f32; 4]| {
            let r = radius(p).max(1e-4);
            for axis in 0..3 {
                let (mut a, mut b) = (p, p);
                a[axis] -= r;
                b[axis] += r;
                overlay.line(a, b, colour);
            }
        };
        for k in &self.keys {
            cross(*k, KEY);
        }
        if let Some(now) = now {
            cross(now, NOW);
        }
    }
}
