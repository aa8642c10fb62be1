//! The scene file's other sections, each checked on its own: `[film]`, `[camera]`,
//! `[[light]]`, `[environment]`, `[sun]`, `[indirect]`, `[medium]` and `[[portal]]`.

use std::path::Path;

use glam::Vec3;

use super::Source;
use crate::error::{Error, Result};
use crate::limits::{MAX_BOUNCES, MAX_COORDINATE, MAX_MEDIUM_GATHER_POINTS};
use crate::math::Aabb;
use crate::scene::file::{
    CameraSection, EnvironmentSection, FilmSection, IndirectSection, LightSection, MediumSection,
    PortalSection, SunSection, Triple,
};
use crate::scene::{
    Camera, DirectionalLight, Environment, EnvironmentLight, Film, Geometry, IndirectSettings,
    LatLong, Lens, LightSet, Medium, OmniLight, OrientedLight, Portal, SKY_MAP_SAMPLES,
    SKY_MAP_WIDTH, Sky, TURBIDITY_RANGE, View,
};

/// `[film]` checked.
pub(super) fn film(src: &Source, section: toml::Spanned<FilmSection>) -> Result<Film> {
    let at = |span, message| src.at(span, message);
    let film_span = section.span();
    let f = section.into_inner();
    for (key, value) in [("width", &f.width), ("height", &f.height), ("spp", &f.spp)] {
        if *value.get_ref() == 0 {
            return Err(at(value.span(), format!("[film] {key} must be at least 1")));
        }
    }
    let film = Film {
        width: f.width.into_inner(),
        height: f.height.into_inner(),
        spp: f.spp.into_inner(),
    };
    if let Some(why) = film.problem() {
        return Err(at(film_span, format!("[film] {why}")));
    }
    Ok(film)
}

/// `[camera]` checked: the view, its lens and its shutter.
pub(super) fn view(src: &Source, section: toml::Spanned<CameraSection>) -> Result<View> {
    let at = |span, message| src.at(span, message);
    let camera_span = section.span();
    let c = section.into_inner();
    let view = View {
        position: Vec3::from(c.position.get_ref().0),
        look_at: Vec3::from(c.look_at.get_ref().0),
        up: Vec3::from(c.up.get_ref().0),
        fov_y_deg: c.fov_y_deg,
        lens: Lens {
            aperture_radius: c.aperture_radius,
            focus_distance: c.focus_distance.unwrap_or_else(|| {
                (Vec3::from(c.look_at.get_ref().0) - Vec3::from(c.position.get_ref().0)).length()
            }),
        },
        shutter: match &c.shutter {
            None => [0.0, 0.0],
            Some(sh) => match sh.get_ref().as_slice() {
                &[open, close] if open.is_finite() && close.is_finite() && open <= close => {
                    [open, close]
                }
                _ => {
                    return Err(at(
                        sh.span(),
                        format!(
                            "[camera] shutter must be [open, close], two finite numbers with open <= close, found {:?}",
                            sh.get_ref()
                        ),
                    ));
                }
            },
        },
    };
    let finite = [&c.position, &c.look_at, &c.up]
        .iter()
        .flat_map(|t| t.get_ref().0)
        .all(|x| x.is_finite());
    for (key, value) in [
        ("position", &c.position),
        ("look_at", &c.look_at),
        ("up", &c.up),
    ] {
        if let Some(why) = beyond_coordinate_limit(&value.get_ref().0) {
            return Err(at(value.span(), format!("[camera] {key}: {why}")));
        }
    }
    let Some(camera) =
        Camera::new(view.position, view.look_at, view.up, view.fov_y_deg, 1, 1).filter(|_| finite)
    else {
        return Err(at(camera_span, "[camera] needs finite values, look_at away from position, up not along the view, and 0 < fov_y_deg < 180".into()));
    };
    if camera.with_lens(view.lens).is_none() {
        return Err(at(
            camera_span,
            format!(
                "[camera] aperture_radius must be a number from 0 to 1e15 and focus_distance a number over 0 and at most 1e20, found {} and {}",
                view.lens.aperture_radius, view.lens.focus_distance
            ),
        ));
    }
    Ok(view)
}

/// The `[[light]]` sections: the scene's own point lights.
pub(super) fn point_lights(
    src: &Source,
    sections: &[toml::Spanned<LightSection>],
) -> Result<LightSet> {
    let at = |span, message| src.at(span, message);
    let mut lights = LightSet::default();
    for l in sections {
        let bad = |what: &str| at(l.span(), format!("[[light]] {what}"));
        let vectors: Vec<(&str, &[f32; 3])> = match l.get_ref() {
            LightSection::Point { position, .. } => vec![("position", position)],
            LightSection::Oriented {
                position, normal, ..
            } => vec![("position", position), ("normal", normal)],
            LightSection::Directional { direction, .. } => vec![("direction", direction)],
        };
        for (key, value) in vectors {
            if let Some(why) = beyond_coordinate_limit(value) {
                return Err(bad(&format!("{key}: {why}")));
            }
        }
        let rgb_ok = |c: &[f32; 3]| c.iter().all(|x| x.is_finite() && *x >= 0.0);
        let vec_ok =
            |v: &[f32; 3]| v.iter().all(|x| x.is_finite()) && Vec3::from(*v).length() > 0.0;
        match l.get_ref() {
            LightSection::Point {
                position,
                intensity,
            } => {
                if !position.iter().all(|x| x.is_finite()) || !rgb_ok(intensity) {
                    return Err(bad(
                        "point: position must be finite and intensity finite and non-negative",
                    ));
                }
                lights.omni.push(OmniLight {
                    position: Vec3::from(*position),
                    intensity: Vec3::from(*intensity),
                });
            }
            LightSection::Oriented {
                position,
                normal,
                intensity,
            } => {
                if !position.iter().all(|x| x.is_finite()) || !vec_ok(normal) || !rgb_ok(intensity)
                {
                    return Err(bad(
                        "oriented: position must be finite, normal non-zero, intensity finite and non-negative",
                    ));
                }
                lights.oriented.push(OrientedLight {
                    position: Vec3::from(*position),
                    normal: Vec3::from(*normal).normalize(),
                    intensity: Vec3::from(*intensity),
                    clamp_distance_squared: 0.0,
                });
            }
            LightSection::Directional {
                direction,
                intensity,
            } => {
                if !vec_ok(direction) || !rgb_ok(intensity) {
                    return Err(bad(
                        "directional: direction must be non-zero and intensity finite and non-negative",
                    ));
                }
                lights.directional.push(DirectionalLight {
                    direction: Vec3::from(*direction).normalize(),
                    intensity: Vec3::from(*intensity),
                });
            }
        }
    }
    Ok(lights)
}

/// `[environment]`: the map, loaded, and how many lights it becomes.
pub(super) fn environment(
    src: &Source,
    section: &EnvironmentSection,
    dir: &Path,
) -> Result<EnvironmentLight> {
    let lights = src.lights_count(&section.lights, "[environment] lights", 1)? as usize;
    let scale = src.finite(&section.scale, "[environment] scale", 0.0)?;
    let rotate = *section.rotate_y_deg.get_ref();
    if !rotate.is_finite() {
        return Err(src.at(
            section.rotate_y_deg.span(),
            "[environment] rotate_y_deg must be finite".into(),
        ));
    }
    let map = LatLong::load(&dir.join(&section.exr))?;
    Ok(EnvironmentLight {
        map: Environment::new(map, scale, rotate),
        lights,
    })
}

/// The `[[portal]]` sections: finite corners and edges within the coordinate limit, the
/// edges not along one line (a portal with no area would block every distant light).
pub(super) fn portals(
    src: &Source,
    sections: &[toml::Spanned<PortalSection>],
) -> Result<Vec<Portal>> {
    sections
        .iter()
        .map(|section| {
            let s = section.get_ref();
            let mut vectors = [Vec3::ZERO; 3];
            for (slot, (key, value)) in
                vectors
                    .iter_mut()
                    .zip([("corner", &s.corner), ("u", &s.u), ("v", &s.v)])
            {
                let v = &value.get_ref().0;
                let why = if v.iter().all(|x| x.is_finite()) {
                    beyond_coordinate_limit(v)
                } else {
                    Some("must be finite".to_string())
                };
                if let Some(why) = why {
                    return Err(src.at(value.span(), format!("[[portal]] {key}: {why}")));
                }
                *slot = Vec3::from(*v);
            }
            let [corner, u, v] = vectors;
            let portal = Portal { corner, u, v };
            if !portal.spans_area() {
                return Err(src.at(
                    section.span(),
                    "[[portal]] u and v must be non-zero and not along one line: the portal is \
                     the parallelogram corner + s u + t v, s and t from 0 to 1"
                        .into(),
                ));
            }
            Ok(portal)
        })
        .collect()
}

/// `[sun]`: the Preetham sky drawn into a map, and the sun as one directional light.
pub(super) fn sun_and_sky(
    src: &Source,
    section: &SunSection,
) -> Result<(EnvironmentLight, DirectionalLight)> {
    let at = |span, message| src.at(span, message);
    let lights = src.lights_count(&section.sky_lights, "[sun] sky_lights", 1)? as usize;
    if let Some(why) = beyond_coordinate_limit(&section.direction.get_ref().0) {
        return Err(at(
            section.direction.span(),
            format!("[sun] direction: {why}"),
        ));
    }
    let scale = src.finite(&section.intensity_scale, "[sun] intensity_scale", 0.0)?;
    let turbidity = *section.turbidity.get_ref();
    if !TURBIDITY_RANGE.contains(&turbidity) {
        return Err(at(
            section.turbidity.span(),
            format!(
                "[sun] turbidity must be between {} and {} (the sky model's fitted range), found {turbidity}",
                TURBIDITY_RANGE.start(),
                TURBIDITY_RANGE.end()
            ),
        ));
    }
    let model = Sky::new(Vec3::from(section.direction.get_ref().0), turbidity)
        .map_err(|msg| at(section.direction.span(), format!("[sun] {msg}")))?;
    let map = LatLong::from_fn(SKY_MAP_WIDTH, SKY_MAP_WIDTH / 2, SKY_MAP_SAMPLES, |d| {
        model.radiance(d)
    });
    let sun = DirectionalLight {
        direction: -model.sun_direction(),
        intensity: model.sun_irradiance() * scale,
    };
    Ok((
        EnvironmentLight {
            map: Environment::new(map, scale, 0.0),
            lights,
        },
        sun,
    ))
}

/// `[indirect]` checked.
pub(super) fn indirect(src: &Source, section: &IndirectSection) -> Result<IndirectSettings> {
    let at = |span, message| src.at(span, message);
    let max_bounces = src.whole(&section.max_bounces, "[indirect] max_bounces", 0)?;
    if max_bounces > MAX_BOUNCES {
        return Err(at(
            section.max_bounces.span(),
            format!(
                "[indirect] max_bounces must be at most {MAX_BOUNCES}, found {max_bounces} \
                 (after 100 diffuse bounces of albedo 0.8 a path carries 2e-10 of its light)"
            ),
        ));
    }
    Ok(IndirectSettings {
        vpls: src.lights_count(&section.vpls, "[indirect] vpls", 0)?,
        max_bounces,
        clamp: src.finite(&section.clamp, "[indirect] clamp", 0.0)?,
    })
}

/// `[medium]` checked: `None` if both coefficients are zero (no medium at all).
pub(super) fn medium_from_section(
    m: &toml::Spanned<MediumSection>,
    geometry: &Geometry,
    at: &dyn Fn(std::ops::Range<usize>, String) -> Error,
) -> Result<Option<Medium>> {
    let section = m.get_ref();
    let coefficient = |value: &toml::Spanned<Triple>, key: &str| {
        let v = value.get_ref().0;
        if v.iter().all(|x| x.is_finite() && *x >= 0.0) && v.iter().all(|x| *x <= MAX_COORDINATE) {
            Ok(Vec3::from(v))
        } else {
            Err(at(
                value.span(),
                format!(
                    "[medium] {key} must be three finite numbers >= 0 (per scene unit) and at most {MAX_COORDINATE:e}, found {v:?}"
                ),
            ))
        }
    };
    let sigma_a = coefficient(&section.sigma_a, "sigma_a")?;
    let sigma_s = coefficient(&section.sigma_s, "sigma_s")?;
    let count = *section.gather_points.get_ref();
    if !(1..=MAX_MEDIUM_GATHER_POINTS as i64).contains(&count) {
        return Err(at(
            section.gather_points.span(),
            format!(
                "[medium] gather_points must be a whole number from 1 to {MAX_MEDIUM_GATHER_POINTS}, found {count}"
            ),
        ));
    }
    let bounds = match &section.bounds {
        None => geometry.bounds(),
        Some(b) => match b.get_ref().as_slice() {
            [lo, hi] => {
                if let Some(why) =
                    beyond_coordinate_limit(&lo.0).or_else(|| beyond_coordinate_limit(&hi.0))
                {
                    return Err(at(b.span(), format!("[medium] bounds: {why}")));
                }
                Aabb {
                    min: Vec3::from(lo.0),
                    max: Vec3::from(hi.0),
                }
            }
            other => {
                return Err(at(
                    b.span(),
                    format!(
                        "[medium] bounds must be two corners [[x0, y0, z0], [x1, y1, z1]], found {} points",
                        other.len()
                    ),
                ));
            }
        },
    };
    let finite = bounds.min.is_finite() && bounds.max.is_finite();
    if !finite || !bounds.min.cmplt(bounds.max).all() {
        let span = section.bounds.as_ref().map_or(m.span(), |b| b.span());
        return Err(at(
            span,
            format!(
                "[medium] bounds must be a box of non-zero size on every axis, min < max, found {:?} to {:?}{}",
                bounds.min.to_array(),
                bounds.max.to_array(),
                if section.bounds.is_none() {
                    " (the scene's bounds: give bounds explicitly)"
                } else {
                    ""
                }
            ),
        ));
    }
    if sigma_a == Vec3::ZERO && sigma_s == Vec3::ZERO {
        return Ok(None);
    }
    Ok(Some(Medium {
        sigma_a,
        sigma_s,
        bounds,
        gather_points: count as u32,
        placement: section.placement,
    }))
}

/// Why a position or direction is beyond [`MAX_COORDINATE`], if it is.
pub(super) fn beyond_coordinate_limit(v: &[f32; 3]) -> Option<String> {
    v.iter().find(|x| x.abs() > MAX_COORDINATE).map(|x| {
        format!(
            "{x:e} is beyond +-{MAX_COORDINATE:e}, the largest coordinate lightcuts takes \
             (the ray tracer's range, with a margin)"
        )
    })
}
