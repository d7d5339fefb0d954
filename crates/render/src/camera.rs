//! Orthographic cameras given by azimuth and elevation around the mesh's up axis.
//!
//! In the up-is-`+y` frame, a camera at azimuth `a` and elevation `e` (degrees) looks at the centre
//! of the mesh's bounding sphere from the direction
//! `d = (sin a cos e, sin e, cos a cos e)` (from the centre towards the eye). Screen axes are
//! `right = (cos a, 0, -sin a)` and `up_s = d x right`, so the image is never rolled and the top view
//! (`e = 90`) has `-z` at the top of the image. Presets: `front` = (0, 0) looks along `-z` (FAUST's
//! bodies face `+z`), `side` = (90, 0) from `+x`, `back` = (180, 0), `top` = (0, 90).
//! A mesh whose up axis is `+z` (or `+x`) is first rotated rigidly (right-handed) so that it is `+y`.

use crate::RenderError;

/// The world axis that points up in the picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UpAxis {
    /// `+x` is up.
    X,
    /// `+y` is up (FAUST, SCAPE, TOSCA as distributed by pyFM; the default).
    #[default]
    Y,
    /// `+z` is up (many CAD and scanner files).
    Z,
}

impl UpAxis {
    /// The rigid rotation taking this axis to `+y`, applied to a point (right-handed, determinant 1):
    /// `Y`: identity; `Z`: `(x, y, z) -> (x, z, -y)`; `X`: `(x, y, z) -> (y, x, -z)`.
    pub fn to_y_up(self, p: [f64; 3]) -> [f64; 3] {
        match self {
            UpAxis::Y => p,
            UpAxis::Z => [p[0], p[2], -p[1]],
            UpAxis::X => [p[1], p[0], -p[2]],
        }
    }
}

/// A viewing direction: azimuth about the up axis and elevation above the horizontal plane, in degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Azimuth in degrees; 0 looks at the front (from `+z`), 90 from `+x`.
    pub azimuth: f64,
    /// Elevation in degrees, in `[-90, 90]`; 90 looks straight down.
    pub elevation: f64,
}

impl Default for View {
    fn default() -> Self {
        View::FRONT
    }
}

impl View {
    /// From `+z`, looking along `-z`.
    pub const FRONT: View = View {
        azimuth: 0.0,
        elevation: 0.0,
    };
    /// From `+x`.
    pub const SIDE: View = View {
        azimuth: 90.0,
        elevation: 0.0,
    };
    /// From `-z`.
    pub const BACK: View = View {
        azimuth: 180.0,
        elevation: 0.0,
    };
    /// From above (`+y`), `-z` at the top of the image.
    pub const TOP: View = View {
        azimuth: 0.0,
        elevation: 90.0,
    };

    /// A view from azimuth and elevation in degrees.
    ///
    /// # Errors
    /// [`RenderError::InvalidInput`] if either is not finite or the elevation is outside `[-90, 90]`.
    pub fn new(azimuth: f64, elevation: f64) -> Result<View, RenderError> {
        if !azimuth.is_finite() || !elevation.is_finite() || elevation.abs() > 90.0 {
            return Err(RenderError::invalid(format!(
                "view ({azimuth}, {elevation}): azimuth and elevation must be finite degrees, elevation in [-90, 90]"
            )));
        }
        Ok(View { azimuth, elevation })
    }

    /// Parse `front`, `side`, `back`, `top` or `AZ,EL` (degrees, e.g. `30,20`; both finite, the
    /// elevation in `[-90, 90]`).
    ///
    /// # Errors
    /// [`RenderError::InvalidInput`] quoting the string and saying what is wrong with it.
    pub fn parse(s: &str) -> Result<View, RenderError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "front" => return Ok(View::FRONT),
            "side" => return Ok(View::SIDE),
            "back" => return Ok(View::BACK),
            "top" => return Ok(View::TOP),
            _ => {}
        }
        let bad = || {
            RenderError::invalid(format!(
                "view '{s}': expected front, side, back, top or AZIMUTH,ELEVATION in degrees (e.g. 30,20)"
            ))
        };
        let (a, e) = s.split_once(',').ok_or_else(bad)?;
        let a: f64 = a.trim().parse().map_err(|_| bad())?;
        let e: f64 = e.trim().parse().map_err(|_| bad())?;
        if !(a.is_finite() && e.is_finite()) {
            return Err(RenderError::invalid(format!(
                "view '{s}': the azimuth and the elevation must be finite numbers of degrees"
            )));
        }
        if e.abs() > 90.0 {
            return Err(RenderError::invalid(format!(
                "view '{s}': the elevation {e} is outside [-90, 90] degrees"
            )));
        }
        View::new(a, e)
    }

    /// The orthonormal camera frame `(right, up_s, d)` in the y-up frame (see the module docs).
    pub fn frame(&self) -> [[f64; 3]; 3] {
        let (sa, ca) = self.azimuth.to_radians().sin_cos();
        let (se, ce) = self.elevation.to_radians().sin_cos();
        let d = [sa * ce, se, ca * ce];
        let right = [ca, 0.0, -sa];
        let up = cross(d, right);
        [right, up, d]
    }
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() < 1e-12)
    }

    #[test]
    fn presets_and_frames() {
        let [r, u, d] = View::FRONT.frame();
        assert!(
            close(r, [1.0, 0.0, 0.0]) && close(u, [0.0, 1.0, 0.0]) && close(d, [0.0, 0.0, 1.0])
        );
        let [r, u, d] = View::SIDE.frame();
        assert!(
            close(r, [0.0, 0.0, -1.0]) && close(u, [0.0, 1.0, 0.0]) && close(d, [1.0, 0.0, 0.0])
        );
        let [_, u, d] = View::TOP.frame();
        assert!(close(d, [0.0, 1.0, 0.0]) && close(u, [0.0, 0.0, -1.0]));
        for v in [View::FRONT, View::BACK, View::new(33.0, -41.0).unwrap()] {
            let [r, u, d] = v.frame();
            // Right-handed orthonormal: r x u = d.
            assert!(close(cross(r, u), d));
            assert!((dot(r, u)).abs() < 1e-12 && (dot(r, r) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn parsing() {
        assert_eq!(View::parse("front").unwrap(), View::FRONT);
        assert_eq!(View::parse(" Top ").unwrap(), View::TOP);
        assert_eq!(
            View::parse("30,20").unwrap(),
            View::new(30.0, 20.0).unwrap()
        );
        assert_eq!(
            View::parse("-45, 10").unwrap(),
            View::new(-45.0, 10.0).unwrap()
        );
        for bad in ["", "frontal", "30", "30,", "a,b", "0,91", "nan,0", "1,2,3"] {
            let e = View::parse(bad).unwrap_err().to_string();
            assert!(e.contains(&format!("'{bad}'")), "{e}");
        }
    }

    #[test]
    fn up_axes_are_rotations() {
        for up in [UpAxis::X, UpAxis::Y, UpAxis::Z] {
            let m = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]].map(|e| up.to_y_up(e));
            // Columns are the images of the basis vectors: determinant +1.
            let det = dot(m[0], cross(m[1], m[2]));
            assert!((det - 1.0).abs() < 1e-12, "{up:?}");
        }
        assert_eq!(UpAxis::Z.to_y_up([0.0, 0.0, 1.0]), [0.0, 1.0, 0.0]);
        assert_eq!(UpAxis::X.to_y_up([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]);
    }
}
