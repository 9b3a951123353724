//! The one description of the entities' state: which fields of the camera, each light and
//! each object pose the world carries from tick to tick, in which order. The snapshot's save
//! ([`Enc`]), its restore ([`Dec`]) and the simulation digest ([`Fnv1a64`]) are three
//! [`Fields`] sinks walking the same description, so a field is saved, restored and digested
//! together or not at all. Each description destructures its struct exhaustively: a field added
//! to `Camera`, `Light` or `ObjectPose` does not compile until it is described here or named as
//! scene data the scenario gives again on resume.
//!
//! The encodings are the sinks' own and unchanged: in a snapshot a variant tag is one byte and
//! an optional float a presence byte then its bits (`snapshot`); in the digest a tag is one
//! 64-bit word and an optional float a presence word then its bits (`digest`).

use anyhow::Result;
use eyelight_scene::scenario::ObjectPose;
use eyelight_scene::{Camera, Light, LightKind};
use glam::{Quat, Vec3};

use super::digest::Fnv1a64;
use super::snapshot::{Dec, Enc};

/// A walk over described fields: writes them (snapshot, digest) or overwrites them (restore).
/// `name` is what a restore error calls the field.
pub trait Fields {
    /// The tag of an enum's variant.
    fn tag(&mut self, name: &str, v: &mut u8) -> Result<()>;
    fn f32(&mut self, name: &str, v: &mut f32) -> Result<()>;
    fn f32s<const N: usize>(&mut self, name: &str, v: &mut [f32; N]) -> Result<()>;
    fn opt_f32(&mut self, name: &str, v: &mut Option<f32>) -> Result<()>;
}

impl Fields for Enc {
    fn tag(&mut self, _: &str, v: &mut u8) -> Result<()> {
        self.u8(*v);
        Ok(())
    }
    fn f32(&mut self, _: &str, v: &mut f32) -> Result<()> {
        Enc::f32(self, *v);
        Ok(())
    }
    fn f32s<const N: usize>(&mut self, _: &str, v: &mut [f32; N]) -> Result<()> {
        Enc::f32s(self, v);
        Ok(())
    }
    fn opt_f32(&mut self, _: &str, v: &mut Option<f32>) -> Result<()> {
        Enc::opt_f32(self, *v);
        Ok(())
    }
}

impl Fields for Dec<'_> {
    fn tag(&mut self, name: &str, v: &mut u8) -> Result<()> {
        *v = self.u8(name)?;
        Ok(())
    }
    fn f32(&mut self, name: &str, v: &mut f32) -> Result<()> {
        *v = Dec::f32(self, name)?;
        Ok(())
    }
    fn f32s<const N: usize>(&mut self, name: &str, v: &mut [f32; N]) -> Result<()> {
        *v = Dec::f32s::<N>(self, name)?;
        Ok(())
    }
    fn opt_f32(&mut self, name: &str, v: &mut Option<f32>) -> Result<()> {
        *v = Dec::opt_f32(self, name)?;
        Ok(())
    }
}

impl Fields for Fnv1a64 {
    fn tag(&mut self, _: &str, v: &mut u8) -> Result<()> {
        self.word(*v as u64);
        Ok(())
    }
    fn f32(&mut self, _: &str, v: &mut f32) -> Result<()> {
        Fnv1a64::f32(self, *v);
        Ok(())
    }
    fn f32s<const N: usize>(&mut self, _: &str, v: &mut [f32; N]) -> Result<()> {
        Fnv1a64::f32s(self, v);
        Ok(())
    }
    fn opt_f32(&mut self, _: &str, v: &mut Option<f32>) -> Result<()> {
        Fnv1a64::opt_f32(self, *v);
        Ok(())
    }
}

fn vec3(f: &mut impl Fields, name: &str, v: &mut Vec3) -> Result<()> {
    let mut a = v.to_array();
    f.f32s(name, &mut a)?;
    *v = Vec3::from_array(a);
    Ok(())
}

fn quat(f: &mut impl Fields, name: &str, v: &mut Quat) -> Result<()> {
    let mut a = v.to_array();
    f.f32s(name, &mut a)?;
    *v = Quat::from_array(a);
    Ok(())
}

/// The camera's state: position, rotation, vertical field of view, aspect, near, far.
pub fn camera(f: &mut impl Fields, c: &mut Camera) -> Result<()> {
    let Camera {
        name: _, // scene data
        position,
        rotation,
        yfov,
        aspect,
        znear,
        zfar,
    } = c;
    vec3(f, "camera position", position)?;
    quat(f, "camera rotation", rotation)?;
    f.f32("camera field of view", yfov)?;
    f.opt_f32("camera aspect", aspect)?;
    f.f32("camera near plane", znear)?;
    f.opt_f32("camera far plane", zfar)
}

/// A light's state: its kind (tag 0 point, 1 spot with inner and outer cone angles, 2
/// directional), position, direction, colour, intensity, range. `id` names the light in an
/// error (a tag no kind has).
pub fn light(f: &mut impl Fields, id: u64, l: &mut Light) -> Result<()> {
    let Light {
        name: _, // scene data
        kind,
        position,
        direction,
        color,
        intensity,
        range,
        stands_in_for: _, // scene data
    } = l;
    let (mut tag, mut inner, mut outer) = match *kind {
        LightKind::Point => (0, 0.0, 0.0),
        LightKind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => (1, inner_cone_angle, outer_cone_angle),
        LightKind::Directional => (2, 0.0, 0.0),
    };
    f.tag("light kind", &mut tag)?;
    *kind = match tag {
        0 => LightKind::Point,
        1 => {
            f.f32("spot inner cone", &mut inner)?;
            f.f32("spot outer cone", &mut outer)?;
            LightKind::Spot {
                inner_cone_angle: inner,
                outer_cone_angle: outer,
            }
        }
        2 => LightKind::Directional,
        k => anyhow::bail!("its light {id:#x} has kind {k}"),
    };
    vec3(f, "light position", position)?;
    vec3(f, "light direction", direction)?;
    f.f32s("light colour", color)?;
    f.f32("light intensity", intensity)?;
    f.opt_f32("light range", range)
}

/// An object's pose: translation, rotation.
pub fn object(f: &mut impl Fields, p: &mut ObjectPose) -> Result<()> {
    let ObjectPose {
        translation,
        rotation,
    } = p;
    vec3(f, "object translation", translation)?;
    quat(f, "object rotation", rotation)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sink that flips the lowest bit of the `k`-th float it visits (every float of every
    /// field, an absent optional one aside), and counts them.
    struct Nudge {
        k: usize,
        seen: usize,
    }

    impl Nudge {
        fn one(&mut self, v: &mut f32) {
            if self.seen == self.k {
                *v = f32::from_bits(v.to_bits() ^ 1);
            }
            self.seen += 1;
        }
    }

    impl Fields for Nudge {
        fn tag(&mut self, _: &str, _: &mut u8) -> Result<()> {
            Ok(())
        }
        fn f32(&mut self, _: &str, v: &mut f32) -> Result<()> {
            self.one(v);
            Ok(())
        }
        fn f32s<const N: usize>(&mut self, _: &str, v: &mut [f32; N]) -> Result<()> {
            v.iter_mut().for_each(|x| self.one(x));
            Ok(())
        }
        fn opt_f32(&mut self, _: &str, v: &mut Option<f32>) -> Result<()> {
            if let Some(x) = v {
                self.one(x);
            }
            Ok(())
        }
    }

    fn spot() -> Light {
        Light {
            name: "spot".into(),
            kind: LightKind::Spot {
                inner_cone_angle: 0.2,
                outer_cone_angle: 0.5,
            },
            position: Vec3::new(1.0, 2.0, 3.0),
            direction: Vec3::new(0.0, -1.0, 0.0),
            color: [1.0, 0.9, 0.8],
            intensity: 120.0,
            range: Some(9.0),
            stands_in_for: None,
        }
    }

    fn digest(l: &Light) -> u64 {
        let mut h = Fnv1a64::default();
        light(&mut h, 7, &mut l.clone()).unwrap();
        h.finish()
    }

    #[test]
    fn every_described_float_is_digested_saved_and_restored() {
        // Each of the spot light's 13 floats (2 cone angles, 3 + 3 position and direction,
        // 3 colour, intensity, range), flipped in its lowest bit, changes the digest and
        // comes back through a snapshot.
        let base = spot();
        let mut count = Nudge {
            k: usize::MAX,
            seen: 0,
        };
        light(&mut count, 7, &mut base.clone()).unwrap();
        assert_eq!(count.seen, 13);
        for k in 0..count.seen {
            let mut changed = base.clone();
            light(&mut Nudge { k, seen: 0 }, 7, &mut changed).unwrap();
            assert_ne!(changed, base, "float {k}");
            assert_ne!(digest(&changed), digest(&base), "float {k} is not digested");
            let mut e = Enc::default();
            light(&mut e, 7, &mut changed.clone()).unwrap();
            let bytes = e.0;
            let mut back = base.clone();
            light(&mut Dec::new(&bytes), 7, &mut back).unwrap();
            assert_eq!(back, changed, "float {k} is not restored");
        }
    }

    #[test]
    fn a_camera_and_a_pose_round_trip_and_a_bad_kind_is_named() {
        let cam = Camera {
            name: "cam".into(),
            position: Vec3::new(0.5, 1.5, -2.0),
            rotation: Quat::from_rotation_y(0.3),
            yfov: 0.9,
            aspect: None,
            znear: 0.05,
            zfar: Some(80.0),
        };
        let mut pose = ObjectPose {
            translation: Vec3::new(3.0, 0.0, 1.0),
            rotation: Quat::from_rotation_x(0.1),
        };
        let mut e = Enc::default();
        camera(&mut e, &mut cam.clone()).unwrap();
        object(&mut e, &mut pose.clone()).unwrap();
        e.u8(9);
        let bytes = e.0;
        let mut d = Dec::new(&bytes);
        let (mut c2, mut p2) = (cam.clone(), ObjectPose::IDENTITY);
        c2.yfov = 0.0;
        camera(&mut d, &mut c2).unwrap();
        object(&mut d, &mut p2).unwrap();
        assert_eq!(c2, cam);
        assert_eq!(p2, pose);
        let err = light(&mut d, 0x2a, &mut spot()).unwrap_err();
        assert_eq!(err.to_string(), "its light 0x2a has kind 9");
        // The digest of a pose is its floats' bits as words, in order.
        let mut h = Fnv1a64::default();
        object(&mut h, &mut pose).unwrap();
        let mut want = Fnv1a64::default();
        want.f32s(&pose.translation.to_array())
            .f32s(&pose.rotation.to_array());
        assert_eq!(h.finish(), want.finish());
    }
}
