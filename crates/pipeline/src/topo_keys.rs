//! [`TopoSettings`] from `KEY=VALUE` text, the one vocabulary of every front end: the command
//! line's `topo:seed=2:pick=orient` and the Python package's `topo_refine(seed=2, pick="orient")`
//! both set each key through [`TopoSettings::set`], so names, domains and messages agree.

use crate::{Energy, Pick, PipelineError, PointConversion, RegionCarrier, Sampling, TopoSettings};

/// The keys [`TopoSettings::set`] knows.
pub const TOPO_KEYS: [&str; 14] = [
    "seed",
    "rounds",
    "regions",
    "iters",
    "data",
    "lap",
    "prox",
    "cw",
    "energy",
    "carrier",
    "sampling",
    "conversion",
    "pick",
    "draws",
];

impl TopoSettings {
    /// The defaults of the method named `base`: `topo`, `proj` (no L-BFGS iterations),
    /// `topo+zoomout` or `proj+zoomout` (then ZoomOut).
    ///
    /// # Errors
    /// [`PipelineError::Invalid`] for another name.
    pub fn for_method(base: &str) -> Result<Self, PipelineError> {
        let (optimize, then_zoomout) = match base {
            "topo" => (true, false),
            "proj" => (false, false),
            "topo+zoomout" => (true, true),
            "proj+zoomout" => (false, true),
            other => {
                return Err(PipelineError::Invalid(format!(
                    "unknown method '{other}' (known: topo, proj, topo+zoomout, proj+zoomout)"
                )))
            }
        };
        Ok(TopoSettings {
            optimize,
            then_zoomout,
            ..TopoSettings::default()
        })
    }

    /// Set `key` from its text `value`: integers for `seed`, `rounds`, `regions`, `iters`,
    /// `draws`; finite weights `>= 0` for `data`, `lap`, `prox`, `cw`; names for `energy`
    /// (`persist`, `cont`, `cont_w2`), `carrier` (`target`, `source`, `both`), `sampling`
    /// (`random`, `fps`), `conversion` (`nearest`, `adjoint`) and `pick` (`0` or `off`, `1` or
    /// `residual`, `class`, `flip`, `orient`, `energy`).
    ///
    /// # Errors
    /// [`PipelineError::Invalid`] as `KEY=VALUE: what is expected`, or naming the known keys.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), PipelineError> {
        let bad = |what: &str| PipelineError::Invalid(format!("{key}={value}: {what}"));
        let int = || {
            value
                .parse::<usize>()
                .map_err(|_| bad("not a non-negative integer"))
        };
        let weight = || {
            value
                .parse::<f64>()
                .ok()
                .filter(|w| *w >= 0.0 && w.is_finite())
                .ok_or_else(|| bad("not a finite weight >= 0"))
        };
        match key {
            "seed" => {
                self.seed = value
                    .parse()
                    .map_err(|_| bad("not a non-negative integer"))?
            }
            "rounds" => self.rounds = int()?,
            "regions" => self.regions = int()?,
            "iters" => self.iterations = int()?,
            "draws" => self.draws = int()?,
            "data" => self.data = weight()?,
            "lap" => self.lap = weight()?,
            "prox" => self.prox = weight()?,
            "cw" => self.cw = weight()?,
            "pick" => {
                self.pick = match value {
                    "0" | "off" => Pick::Off,
                    "1" | "residual" => Pick::Residual,
                    "class" => Pick::Class,
                    "flip" => Pick::Flip,
                    "orient" => Pick::Orient,
                    "energy" => Pick::Energy,
                    _ => return Err(bad("0, 1, class, flip, orient or energy")),
                }
            }
            "energy" => {
                self.energy = match value {
                    "persist" => Energy::Persist,
                    "cont" => Energy::Cont,
                    "cont_w2" => Energy::ContW2,
                    _ => return Err(bad("known: persist, cont, cont_w2")),
                }
            }
            "carrier" => {
                self.carrier = match value {
                    "target" => RegionCarrier::Target,
                    "source" => RegionCarrier::Source,
                    "both" => RegionCarrier::Both,
                    _ => return Err(bad("known: target, source, both")),
                }
            }
            "sampling" => {
                self.sampling = match value {
                    "random" => Sampling::Random,
                    "fps" => Sampling::Fps,
                    _ => return Err(bad("known: random, fps")),
                }
            }
            "conversion" => {
                self.conversion = match value {
                    "nearest" => PointConversion::Nearest,
                    "adjoint" => PointConversion::Adjoint,
                    _ => return Err(bad("known: nearest, adjoint")),
                }
            }
            _ => {
                return Err(PipelineError::Invalid(format!(
                    "unknown setting '{key}' (known: {})",
                    TOPO_KEYS.join(", ")
                )))
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_sets_its_field_and_bad_values_name_the_key() {
        let mut t = TopoSettings::for_method("proj+zoomout").unwrap();
        assert!(!t.optimize && t.then_zoomout);
        for (k, v) in [
            ("seed", "3"),
            ("rounds", "7"),
            ("regions", "4"),
            ("iters", "2"),
            ("draws", "5"),
            ("data", "0.5"),
            ("lap", "10"),
            ("prox", "1e-3"),
            ("cw", "2"),
            ("energy", "cont_w2"),
            ("carrier", "both"),
            ("sampling", "fps"),
            ("conversion", "adjoint"),
            ("pick", "orient"),
        ] {
            t.set(k, v).unwrap();
        }
        assert_eq!(
            (t.seed, t.rounds, t.regions, t.iterations, t.draws),
            (3, 7, 4, 2, 5)
        );
        assert_eq!((t.data, t.lap, t.prox, t.cw), (0.5, 10.0, 1e-3, 2.0));
        assert_eq!(
            (t.energy, t.carrier, t.sampling, t.conversion, t.pick),
            (
                Energy::ContW2,
                RegionCarrier::Both,
                Sampling::Fps,
                PointConversion::Adjoint,
                Pick::Orient
            )
        );
        for (k, v, want) in [
            ("rounds", "x", "rounds=x: not a non-negative integer"),
            ("lap", "-1", "lap=-1: not a finite weight"),
            ("cw", "inf", "cw=inf: not a finite weight"),
            ("pick", "2", "pick=2: 0, 1, class"),
            ("colour", "red", "unknown setting 'colour' (known: seed,"),
        ] {
            let e = t.set(k, v).unwrap_err().to_string();
            assert!(e.contains(want), "{e}");
        }
        assert!(TopoSettings::for_method("flip").is_err());
    }
}
