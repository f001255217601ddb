//! Payloads: rigid bodies added to a link of the true model (paper sec. V-B).

use crate::ControlError;
use nac_multibody::Model;
use nac_spatial::{Se3, Vec10};
use nac_spd::Shape;

/// A uniform solid of given mass, placed at `pose` in the frame `frame` of
/// a model (a link or a fixed frame such as a tool plate).
#[derive(Clone, Debug, PartialEq)]
pub struct Payload {
    /// A name for messages and files (e.g. `Ellipsoid2`).
    pub name: String,
    /// Its shape.
    pub shape: Shape,
    /// Its mass (kg).
    pub mass: f64,
    /// The pose of the shape's own frame (centre, symmetry axes) in `frame`.
    pub pose: Se3,
    /// The frame it is attached in.
    pub frame: String,
}

impl Payload {
    /// Its parameters in `frame`'s coordinates, `T P T^T`.
    ///
    /// # Errors
    /// [`ControlError::Payload`] for a non-positive mass or size.
    pub fn params_in_frame(&self) -> Result<Vec10, ControlError> {
        self.shape
            .params_at(self.mass, &self.pose)
            .map_err(|e| ControlError::Payload { name: self.name.clone(), message: e.to_string() })
    }

    /// Adds the payload to the body its frame is fixed to; returns that body.
    ///
    /// # Errors
    /// [`ControlError::Payload`] for a bad shape or an unknown frame.
    pub fn attach_to(&self, model: &mut Model) -> Result<usize, ControlError> {
        let phi = self.params_in_frame()?;
        model
            .attach(&self.frame, &phi)
            .map_err(|e| ControlError::Payload { name: self.name.clone(), message: e.to_string() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nac_spatial::Vec3;

    #[test]
    fn attaching_moves_mass_to_the_body() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf");
        let mut model = Model::from_urdf_file(path).unwrap();
        let before = model.link_params(6)[0];
        let p = Payload {
            name: "Sphere".into(),
            shape: Shape::Sphere { radius: 0.05 },
            mass: 3.0,
            pose: Se3::from_translation(Vec3::new(0.0, 0.0, 0.1)),
            frame: "tool_plate_link".into(),
        };
        assert_eq!(p.attach_to(&mut model).unwrap(), 6);
        assert!((model.link_params(6)[0] - before - 3.0).abs() < 1e-12);
        let bad = Payload { frame: "nowhere".into(), ..p.clone() };
        let e = bad.attach_to(&mut model).unwrap_err().to_string();
        assert!(e.contains("Sphere") && e.contains("nowhere"), "{e}");
        let bad = Payload { mass: -1.0, ..p };
        assert!(bad.params_in_frame().unwrap_err().to_string().contains("mass"));
    }
}
