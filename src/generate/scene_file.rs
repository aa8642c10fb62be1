//! The scene.toml of a generated scene: camera, the light counts of [`Lights`], sun and sky or
//! environment map, the portals they shine through, indirect light, and a `[[material]]`
//! section for each Ward material (which MTL cannot describe).

use glam::Vec3;

use super::Lights;
use super::mesh::Mtl;

/// Image size of every generated scene's camera, pixels.
pub const FILM: (u32, u32) = (640, 480);

/// Everything scene.toml says besides the mesh.
#[derive(Clone, Debug)]
pub struct SceneSpec {
    /// Comment lines at the top: what the scene is, its units.
    pub about: String,
    /// Eye position.
    pub eye: Vec3,
    /// Point looked at.
    pub look_at: Vec3,
    /// Vertical field of view, degrees.
    pub fov_y_deg: f32,
    /// The light counts.
    pub lights: Lights,
    /// `[environment]`: the map's file name and its radiance scale, when `lights.environment`
    /// is not 0.
    pub environment: Option<(String, f32)>,
    /// `[sun]`: direction toward the sun, turbidity and intensity scale, when `lights.sun`
    /// is 1.
    pub sun: Option<(Vec3, f32, f32)>,
    /// `[[portal]]`: the openings of a closed exterior through which the sun and sky get in,
    /// each its corner and two edges (none for a scene open to the sky).
    pub portals: Vec<[Vec3; 3]>,
    /// `[indirect] max_bounces`.
    pub max_bounces: u32,
    /// `[indirect] clamp`, a fraction of the scene's diagonal.
    pub clamp: f32,
}

/// The portal of the opening `hole` ([s0, t0, s1, t1]) of a wall whose coordinates run along
/// `u` and `v` from `origin` (as [`Mesh::wall`](super::mesh::Mesh::wall) cuts it): its
/// corner and edges.
pub fn portal_of(origin: Vec3, (u, v): (Vec3, Vec3), hole: [f32; 4]) -> [Vec3; 3] {
    let [s0, t0, s1, t1] = hole;
    [origin + s0 * u + t0 * v, (s1 - s0) * u, (t1 - t0) * v]
}

/// `v` as a TOML array of floats.
fn array(v: Vec3) -> String {
    format!("[{:?}, {:?}, {:?}]", v.x, v.y, v.z)
}

impl SceneSpec {
    /// The scene.toml text for the mesh `obj` with `materials`.
    pub fn text(&self, obj: &str, materials: &[Mtl]) -> String {
        let mut t = String::new();
        let mut w = |s: String| t.push_str(&s);
        for line in self.about.lines() {
            w(format!("# {line}\n"));
        }
        let (width, height) = FILM;
        w(format!(
            "\n[film]\nwidth = {width}\nheight = {height}\n\n\
             [camera]\nposition = {}\nlook_at = {}\nup = [0.0, 1.0, 0.0]\nfov_y_deg = {:?}\n\n\
             [[mesh]]\nobj = \"{obj}\"\n",
            array(self.eye),
            array(self.look_at),
            self.fov_y_deg
        ));
        for m in materials {
            if let Some(alpha) = m.ward {
                w(format!(
                    "\n# MTL has no Ward model: this replaces the Phong stand-in of the MTL file.\n\
                     [[material]]\nname = \"{}\"\ntype = \"ward\"\nalbedo = {}\nspecular = {}\n\
                     roughness = {alpha:?}\n",
                    m.name,
                    array(Vec3::from(m.kd)),
                    array(Vec3::from(m.ks))
                ));
            }
        }
        let l = &self.lights;
        w(format!(
            "\n# Oriented point lights over all emissive (Ke) faces together.\n\
             [area_lights]\nsamples = {}\n",
            l.area
        ));
        if let Some((exr, scale)) = &self.environment {
            w(format!(
                "\n[environment]\nexr = \"{exr}\"\nscale = {scale:?}\nlights = {}\n",
                l.environment
            ));
        }
        if let Some((direction, turbidity, intensity_scale)) = self.sun {
            w(format!(
                "\n# Preetham sun and sky (kcd/m^2 and klx), scaled to the interior's exposure.\n\
                 [sun]\ndirection = {}\nturbidity = {turbidity:?}\n\
                 intensity_scale = {intensity_scale:?}\nsky_lights = {}\n",
                array(direction),
                l.sky
            ));
        }
        if !self.portals.is_empty() {
            w("\n# The exterior's openings: the sun and sky get in only through them.\n".into());
        }
        for [corner, u, v] in &self.portals {
            w(format!(
                "[[portal]]\ncorner = {}\nu = {}\nv = {}\n",
                array(*corner),
                array(*u),
                array(*v)
            ));
        }
        w(format!(
            "\n[indirect]\nvpls = {}\nmax_bounces = {}\nclamp = {:?}\n\n\
             [render]\nmethod = \"lightcuts\"\nseed = 1\n",
            l.vpls, self.max_bounces, self.clamp
        ));
        t
    }
}
