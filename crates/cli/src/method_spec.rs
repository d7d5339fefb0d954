//! The command line's spelling of methods — `init`, `icp`, `zoomout`, and `topo`, `proj`,
//! `topo+zoomout`, `proj+zoomout` with `:key=value` settings — parsed at the edge into the
//! pipeline's typed [`MethodSpec`].

use crate::error::CliError;
use tofu_pipeline::{Method, MethodSpec, TopoSettings};

/// The method a `--methods` / `--refine` entry names.
///
/// `topo` is the paper's 7.4 (5 rounds of 5 random regions on the TARGET, 12 L-BFGS iterations on
/// E_persist, projection), `proj` the same rounds with the energy off, `topo+zoomout` /
/// `proj+zoomout` the same followed by ZoomOut. Their settings follow colons, e.g.
/// `topo:seed=2:rounds=10:regions=5:iters=12:energy=cont:carrier=both:sampling=fps:conversion=adjoint`,
/// with the weights `data=W`, `lap=W`, `prox=W`, `cw=W`, `pick=0|1|class|flip|orient|energy`
/// and `draws=N` ([`TopoSettings::set`] parses each; [`TopoSettings`] documents them).
pub fn parse_method(spec: &str) -> Result<MethodSpec, CliError> {
    let mut parts = spec.split(':');
    let base = parts.next().unwrap_or_default();
    match base {
        "init" | "icp" | "zoomout" if spec.contains(':') => {
            return Err(CliError::usage(format!(
                "method '{spec}': {base} takes no settings"
            )))
        }
        "init" => return Ok(MethodSpec::Init),
        "icp" => return Ok(MethodSpec::Icp),
        "zoomout" => return Ok(MethodSpec::Zoomout),
        "" => {
            return Err(CliError::usage(format!(
                "method '{spec}': no method name (an empty --refine, or a --methods list with \
                 two commas in a row or one at an end)"
            )))
        }
        _ => {}
    }
    let mut t = TopoSettings::for_method(base).map_err(|_| {
        let within = if spec == base {
            String::new()
        } else {
            format!("method '{spec}': ")
        };
        CliError::usage(format!(
            "{within}unknown method '{base}' (known: init, icp, zoomout, topo, proj, \
             topo+zoomout, proj+zoomout)"
        ))
    })?;
    for kv in parts {
        let (key, value) = kv
            .split_once('=')
            .ok_or_else(|| CliError::usage(format!("method '{spec}': '{kv}' is not key=value")))?;
        t.set(key, value)
            .map_err(|e| CliError::usage(format!("method '{spec}': {e}")))?;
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
    use tofu_pipeline::{Pick, RegionCarrier};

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
            ("none:seed=1", "method 'none:seed=1': unknown method 'none'"),
            // A list split on its commas gives empty names: `init,,icp`.
            ("", "no method name"),
            (":seed=1", "no method name"),
        ] {
            let e = method_by_name(spec).err().expect(spec).to_string();
            assert!(e.contains(want), "{spec}: {e}");
        }
    }
}
