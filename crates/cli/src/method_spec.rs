//! The command line's spelling of methods — `init`, `icp`, `zoomout`, and `topo`, `proj`,
//! `topo+zoomout`, `proj+zoomout` with `:key=value` settings — parsed at the edge into the
//! pipeline's typed [`MethodSpec`].

use crate::error::CliError;
use tofu_pipeline::{
    Energy, Method, MethodSpec, Pick, PointConversion, RegionCarrier, Sampling, TopoSettings,
};

/// The method a `--methods` / `--refine` entry names.
///
/// `topo` is the paper's 7.4 (5 rounds of 5 random regions on the TARGET, 12 L-BFGS iterations on
/// E_persist, projection), `proj` the same rounds with the energy off, `topo+zoomout` /
/// `proj+zoomout` the same followed by ZoomOut. Their settings follow colons, e.g.
/// `topo:seed=2:rounds=10:regions=5:iters=12:energy=cont:carrier=both:sampling=fps:conversion=adjoint`,
/// with the weights `data=W`, `lap=W`, `prox=W`, `cw=W`, `pick=0|1|class|flip|orient|energy`
/// and `draws=N` ([`TopoSettings`] documents each).
pub fn parse_method(spec: &str) -> Result<MethodSpec, CliError> {
    let mut parts = spec.split(':');
    let base = parts.next().unwrap_or_default();
    let (optimize, then_zoomout) = match base {
        "init" | "icp" | "zoomout" if spec.contains(':') => {
            return Err(CliError::usage(format!(
                "method '{spec}': {base} takes no settings"
            )))
        }
        "init" => return Ok(MethodSpec::Init),
        "icp" => return Ok(MethodSpec::Icp),
        "zoomout" => return Ok(MethodSpec::Zoomout),
        "topo" => (true, false),
        "proj" => (false, false),
        "topo+zoomout" => (true, true),
        "proj+zoomout" => (false, true),
        other => {
            return Err(CliError::usage(format!(
                "unknown method '{other}' (known: init, icp, zoomout, topo, proj, topo+zoomout, \
                 proj+zoomout)"
            )))
        }
    };
    let mut t = TopoSettings {
        optimize,
        then_zoomout,
        ..TopoSettings::default()
    };
    for kv in parts {
        let (key, value) = kv
            .split_once('=')
            .ok_or_else(|| CliError::usage(format!("method '{spec}': '{kv}' is not key=value")))?;
        let bad = |what: &str| CliError::usage(format!("method '{spec}': {key}={value}: {what}"));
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
                t.seed = value
                    .parse()
                    .map_err(|_| bad("not a non-negative integer"))?
            }
            "pick" => {
                t.pick = match value {
                    "0" => Pick::Off,
                    "1" => Pick::Residual,
                    "class" => Pick::Class,
                    "flip" => Pick::Flip,
                    "orient" => Pick::Orient,
                    "energy" => Pick::Energy,
                    _ => return Err(bad("0, 1, class, flip, orient or energy")),
                }
            }
            "rounds" => t.rounds = int()?,
            "draws" => t.draws = int()?,
            "regions" => t.regions = int()?,
            "iters" => t.iterations = int()?,
            "data" => t.data = weight()?,
            "lap" => t.lap = weight()?,
            "prox" => t.prox = weight()?,
            "cw" => t.cw = weight()?,
            "energy" => {
                t.energy = match value {
                    "persist" => Energy::Persist,
                    "cont" => Energy::Cont,
                    "cont_w2" => Energy::ContW2,
                    _ => return Err(bad("known: persist, cont, cont_w2")),
                }
            }
            "carrier" => {
                t.carrier = match value {
                    "target" => RegionCarrier::Target,
                    "source" => RegionCarrier::Source,
                    "both" => RegionCarrier::Both,
                    _ => return Err(bad("known: target, source, both")),
                }
            }
            "sampling" => {
                t.sampling = match value {
                    "random" => Sampling::Random,
                    "fps" => Sampling::Fps,
                    _ => return Err(bad("known: random, fps")),
                }
            }
            "conversion" => {
                t.conversion = match value {
                    "nearest" => PointConversion::Nearest,
                    "adjoint" => PointConversion::Adjoint,
                    _ => return Err(bad("known: nearest, adjoint")),
                }
            }
            _ => {
                return Err(CliError::usage(format!(
                    "method '{spec}': unknown setting '{key}' (known: seed, rounds, regions, \
                     iters, data, lap, prox, cw, energy, carrier, sampling, conversion, pick, \
                     draws)"
                )))
            }
        }
    }
    Ok(MethodSpec::Topo(t))
}

/// The method `spec` names, reported under `spec` itself.
pub fn method_by_name(spec: &str) -> Result<Box<dyn Method>, CliError> {
    parse_method(spec)?
        .build(spec)
        .map_err(|e| CliError::usage(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_settings_parse_into_the_typed_spec() {
        assert_eq!(parse_method("zoomout").unwrap(), MethodSpec::Zoomout);
        let MethodSpec::Topo(t) =
            parse_method("proj+zoomout:seed=3:carrier=both:lap=10:pick=energy").unwrap()
        else {
            panic!("not topo")
        };
        assert!(!t.optimize && t.then_zoomout);
        assert_eq!((t.seed, t.lap), (3, 10.0));
        assert_eq!((t.carrier, t.pick), (RegionCarrier::Both, Pick::Energy));
        // The spec is data: it survives JSON.
        let spec = MethodSpec::Topo(t);
        let json = serde_json::to_string(&spec).unwrap();
        assert_eq!(serde_json::from_str::<MethodSpec>(&json).unwrap(), spec);
    }

    #[test]
    fn bad_specs_are_one_line_errors_naming_the_setting() {
        for (spec, want) in [
            ("topo:rounds=0", "rounds must be at least 1"),
            ("topo:draws=0", "draws must be at least 1"),
            ("topo:lap=-1", "lap=-1: not a finite weight"),
            ("topo:cw=inf", "cw=inf: not a finite weight"),
            ("topo:bogus=1", "unknown setting 'bogus'"),
            ("topo:seed", "'seed' is not key=value"),
            ("icp:seed=1", "icp takes no settings"),
            ("nope", "unknown method 'nope'"),
        ] {
            let e = method_by_name(spec).err().expect(spec).to_string();
            assert!(e.contains(want), "{spec}: {e}");
        }
    }
}
