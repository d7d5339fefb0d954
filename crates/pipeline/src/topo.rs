//! The paper's topological refinement of functional maps (section 7.4) and its variants as one
//! method, [`Topo`], configured by [`TopoSettings`]; and the unsupervised judges its `pick`
//! policies consult.

use crate::method::{MapOutput, Method};
use crate::{PairInput, PipelineError};
use tofu_fmaps::convert::fmap_12_from_p2p_21;
use tofu_fmaps::orientation::{orientation_operators, orientation_score};
use tofu_fmaps::residual::descriptor_residual;
use tofu_fmaps::zoomout::{zoomout_refine, ZoomOutOptions};
use tofu_topo::continuity::MapEnergy;
use tofu_topo::refine::{
    refine_74, Carrier, Conversion, DataTerm, RefineOptions, RefinePair, SeedSampling,
    PAPER_74_REGIONS, PAPER_74_ROUNDS,
};

/// The paper's topological refinement (section 7.4) and its variants, as one configurable method:
/// `rounds` rounds of `regions` random geodesic Voronoi regions on the TARGET (shape 1), at most
/// `options.iterations` L-BFGS iterations on the continuity energy with the constant column fixed,
/// then `C -> p2p -> C` ([`tofu_topo::refine`]). `proj` is the same with no iterations (the
/// ablation); `then_zoomout` runs ZoomOut from the refined map.
pub struct Topo {
    name: String,
    rounds: usize,
    regions: usize,
    options: RefineOptions,
    data_weight: f64,
    then_zoomout: bool,
    /// `pick=...` other than `0`: also compute the map without the energy from the same start
    /// (`proj`'s rounds for `topo`, plain ZoomOut from the initial map for `topo+zoomout`) and keep
    /// it instead of the refined map when the [`Pick`]'s judge prefers it: the landmarks' wave
    /// kernel maps ([`descriptor_residual`] on those columns; all columns without landmarks), the
    /// symmetry class, the orientation score or the continuity energy on fixed regions. Guards
    /// against the energy flipping a map onto its mirror image, which it cannot tell from the
    /// right one.
    pick: Pick,
    /// `draws=N`: refine the same start with `N` independent region draws (seeds `seed N + d`,
    /// `d < N`) and keep the medoid ([`tofu_topo::consensus::medoid`]) of those `N` maps and the map
    /// without the energy, so that a mirror flip is kept only when most draws agree on it; with
    /// `pick=energy`, the one of those `N + 1` maps the continuity judge prefers. Default
    /// 1 (one draw, seed `seed`); ignored without iterations (`proj`: every draw is the same).
    draws: usize,
}

/// How a topological method may fall back on the map computed without the energy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Pick {
    /// Always the refined map. The default.
    #[default]
    Off,
    /// The map that preserves the landmarks' wave kernel maps better.
    Residual,
    /// The map without the energy when the refined one moved more than 30% (`CLASS_FRACTION`) of
    /// the vertices of shape 2 farther than `0.1 sqrt(area_1)` (`CLASS_DISTANCE`, in space) from
    /// it: a change of symmetry class (a mirror flip), which the energy cannot tell from a repair.
    Class,
    /// [`Pick::Class`]'s test decides *whether* the two maps disagree on the symmetry class, and
    /// [`Pick::Residual`]'s landmark test *which* class is right: the refined map is kept unless it
    /// left the class of the map without the energy and preserves the landmarks' wave kernel maps
    /// worse than it. Small disagreements (where the energy repairs, and the residual cannot see
    /// it) always keep the refined map; only a flip is arbitrated by the landmark.
    Flip,
    /// As [`Pick::Flip`], but a flip is arbitrated by the orientation score of Ren et al. 2018
    /// ([`tofu_fmaps::orientation::orientation_score`] over the operators of every matching
    /// descriptor, at the initial map's size): of two maps in different symmetry classes the one
    /// that preserves the orientation of the surface is kept, which no symmetric descriptor and
    /// no continuity energy can tell.
    Orient,
    /// The map with the lower continuity energy on a fixed draw of 20 (`JUDGE_REGIONS`)
    /// farthest-point regions on each shape ([`tofu_topo::refine::RefinePair::continuity_of`], the
    /// same for every seed): the paper's energy as a judge instead of an objective. It sees maps that send part of
    /// a region elsewhere (a limb to the mirror limb while the body stays direct), not global
    /// mirror images.
    Energy,
}

/// Regions per shape of [`Pick::Energy`]'s judge.
const JUDGE_REGIONS: usize = 20;

/// Seed of [`Pick::Energy`]'s judge (the first farthest-point seed), fixed so that every region
/// seed of a method is judged by the same regions.
const JUDGE_SEED: u64 = 0x006a_7564_6765;

/// A judge of one point map `p2p_21`.
type MapJudge<'a> = &'a dyn Fn(&[usize]) -> Result<f64, tofu_fmaps::FmapError>;

/// A judge of several point maps at once (on common regions).
type MapsJudge<'a> = &'a dyn Fn(&[&[usize]]) -> Result<Vec<f64>, PipelineError>;

/// The unsupervised judges a pick may consult, each on point maps `p2p_21`.
struct Judges<'a> {
    /// The landmarks' descriptor residual (lower is better).
    residual: MapJudge<'a>,
    /// The orientation score (higher is better).
    orientation: MapJudge<'a>,
    /// The continuity energies of the maps on the judge's regions (lower is better).
    continuity: MapsJudge<'a>,
}

/// Fraction of moved vertices that makes [`Pick::Class`] reject the refined map.
const CLASS_FRACTION: f64 = 0.3;

/// Distance, in units of `sqrt(area_1)`, beyond which [`Pick::Class`] counts a vertex as moved.
const CLASS_DISTANCE: f64 = 0.1;

/// Fraction of the vertices `y` of shape 2 with `|x(a[y]) - x(b[y])| > CLASS_DISTANCE sqrt(area)` for
/// two point maps `a`, `b` into `mesh`.
fn moved_fraction(
    mesh: &tofu_geometry::mesh::TriMesh,
    a: &[usize],
    b: &[usize],
) -> Result<f64, PipelineError> {
    let limit = CLASS_DISTANCE * mesh.area().sqrt();
    Ok(tofu_topo::consensus::moved_fraction(
        mesh.vertices(),
        a,
        b,
        limit,
    )?)
}

/// The energy summed over the regions' images (`energy=`; [`MapEnergy`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Energy {
    /// `Pers_1` of each image's diagram (the paper's Eq. 11). The default.
    #[default]
    Persist,
    /// Bottleneck distance to the indicator's diagram (Eq. 10).
    Cont,
    /// Squared 2-Wasserstein distance to the indicator's diagram.
    ContW2,
}

/// The shape that carries the regions (`carrier=`; [`Carrier`], whose names follow the paper's
/// source/target, the reverse of the pipeline's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RegionCarrier {
    /// Regions on shape 1, the pipeline's TARGET ([`Carrier::Source`]). The default.
    #[default]
    Target,
    /// Regions on shape 2, the SOURCE ([`Carrier::Target`]).
    Source,
    /// Regions on both shapes ([`Carrier::Both`]).
    Both,
}

/// How region seeds are drawn (`sampling=`; [`SeedSampling`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sampling {
    /// Uniformly random vertices (the paper). The default.
    #[default]
    Random,
    /// Farthest-point sampling.
    Fps,
}

/// The point map of the projection step (`conversion=`; [`Conversion`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PointConversion {
    /// Nearest neighbours of `Phi2` rows among `Phi1 C^T` rows (the paper's). The default.
    #[default]
    Nearest,
    /// Nearest neighbours of `Phi2 C` rows among `Phi1` rows.
    Adjoint,
}

/// The settings of [`Topo`], as data. Every field has the command line's name (`topo:KEY=VALUE`)
/// and its default; `{}` in JSON is the paper's `topo`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TopoSettings {
    /// Minimise the energy in each round (`topo`); `false` keeps only the projections (`proj`,
    /// the ablation: the same rounds with no L-BFGS iteration).
    pub optimize: bool,
    /// Run ZoomOut from the refined map (`topo+zoomout`, `proj+zoomout`).
    pub then_zoomout: bool,
    /// Seed of the region draws (`seed=`).
    pub seed: u64,
    /// Rounds of regions (`rounds=`, 1 to 10000; default 5).
    pub rounds: usize,
    /// Regions per round (`regions=`, at least 1; the paper's 5).
    pub regions: usize,
    /// L-BFGS iterations per round (`iters=`; the paper's 12).
    pub iterations: usize,
    /// Weight of descriptor preservation (`data=`, finite, >= 0; default 0).
    pub data: f64,
    /// Weight of Laplacian commutativity (`lap=`).
    pub lap: f64,
    /// Weight of proximity to the round's start (`prox=`).
    pub prox: f64,
    /// Weight of the continuity energy itself (`cw=`, default 1).
    pub cw: f64,
    /// The energy (`energy=persist|cont|cont_w2`).
    pub energy: Energy,
    /// Which shape carries the regions (`carrier=target|source|both`).
    pub carrier: RegionCarrier,
    /// How seeds are drawn (`sampling=random|fps`).
    pub sampling: Sampling,
    /// The projection's point map (`conversion=nearest|adjoint`).
    pub conversion: PointConversion,
    /// Fall back on the map without the energy when a judge prefers it (`pick=`; [`Pick`]).
    pub pick: Pick,
    /// Independent region draws whose medoid is kept (`draws=`, 1 to 1000).
    pub draws: usize,
}

impl Default for TopoSettings {
    fn default() -> Self {
        let o = RefineOptions::default();
        TopoSettings {
            optimize: true,
            then_zoomout: false,
            seed: o.seed,
            rounds: PAPER_74_ROUNDS,
            regions: PAPER_74_REGIONS,
            iterations: o.iterations,
            data: 0.0,
            lap: o.laplacian,
            prox: o.proximity,
            cw: o.continuity_weight,
            energy: Energy::default(),
            carrier: RegionCarrier::default(),
            sampling: Sampling::default(),
            conversion: PointConversion::default(),
            pick: Pick::Off,
            draws: 1,
        }
    }
}

impl TopoSettings {
    /// The refinement options these settings mean (without the data term, which needs the
    /// pair's descriptors).
    pub fn refine_options(&self) -> RefineOptions {
        RefineOptions {
            seed: self.seed,
            iterations: if self.optimize { self.iterations } else { 0 },
            laplacian: self.lap,
            proximity: self.prox,
            continuity_weight: self.cw,
            energy: match self.energy {
                Energy::Persist => MapEnergy::Persist,
                Energy::Cont => MapEnergy::Cont,
                Energy::ContW2 => MapEnergy::ContW2,
            },
            carrier: match self.carrier {
                RegionCarrier::Target => Carrier::Source,
                RegionCarrier::Source => Carrier::Target,
                RegionCarrier::Both => Carrier::Both,
            },
            sampling: match self.sampling {
                Sampling::Random => SeedSampling::Random,
                Sampling::Fps => SeedSampling::Farthest,
            },
            conversion: match self.conversion {
                PointConversion::Nearest => Conversion::Nearest,
                PointConversion::Adjoint => Conversion::Adjoint,
            },
            ..RefineOptions::default()
        }
    }
}

/// The most rounds a topological method runs: each is a Voronoi partition of a shape and an
/// optimisation, and keeps a log (the paper runs 5).
pub(crate) const MAX_ROUNDS: usize = 10_000;

/// The most region draws a topological method makes: every draw is a whole refinement, kept in
/// memory until the medoid of all of them, which compares every pair, is found (3 are enough to
/// outvote a mirror flip).
pub(crate) const MAX_DRAWS: usize = 1_000;

impl Topo {
    /// The method with these settings, reported under `name`.
    ///
    /// # Errors
    /// [`PipelineError::Invalid`] naming the setting: `rounds`, `regions` or `draws` of 0, more
    /// than 10000 rounds or 1000 draws (`MAX_ROUNDS`, `MAX_DRAWS`: a larger count would exhaust
    /// memory before the user's patience), or a weight (`data`, `lap`, `prox`, `cw`)
    /// negative or not finite. Regions are checked against the shape when the method runs.
    pub fn new(name: String, s: TopoSettings) -> Result<Topo, PipelineError> {
        let bad = |what: String| PipelineError::Invalid(format!("method '{name}': {what}"));
        for (key, v, max) in [
            ("rounds", s.rounds, MAX_ROUNDS),
            ("regions", s.regions, usize::MAX),
            ("draws", s.draws, MAX_DRAWS),
        ] {
            if v == 0 {
                return Err(bad(format!("{key} must be at least 1")));
            }
            if v > max {
                return Err(bad(format!("{key}={v} is more than {max}")));
            }
        }
        for (key, w) in [
            ("data", s.data),
            ("lap", s.lap),
            ("prox", s.prox),
            ("cw", s.cw),
        ] {
            if !(w.is_finite() && w >= 0.0) {
                return Err(bad(format!("{key}={w}: not a finite weight >= 0")));
            }
        }
        Ok(Topo {
            options: s.refine_options(),
            rounds: s.rounds,
            regions: s.regions,
            data_weight: s.data,
            then_zoomout: s.then_zoomout,
            pick: s.pick,
            draws: s.draws,
            name,
        })
    }
}

impl Topo {
    /// Whether `pick` prefers the map without the energy (`ablation`) to the refined one, by
    /// the `judges` it consults.
    fn prefer_ablation(
        &self,
        mesh1: &tofu_geometry::mesh::TriMesh,
        ablation: &[usize],
        refined: &[usize],
        judges: &Judges<'_>,
    ) -> Result<bool, PipelineError> {
        let (residual, orientation) = (judges.residual, judges.orientation);
        Ok(match self.pick {
            Pick::Off => false,
            Pick::Residual => residual(ablation)? < residual(refined)?,
            Pick::Class => moved_fraction(mesh1, ablation, refined)? > CLASS_FRACTION,
            Pick::Flip => {
                moved_fraction(mesh1, ablation, refined)? > CLASS_FRACTION
                    && residual(ablation)? < residual(refined)?
            }
            Pick::Orient => {
                moved_fraction(mesh1, ablation, refined)? > CLASS_FRACTION
                    && orientation(ablation)? > orientation(refined)?
            }
            Pick::Energy => {
                let e = (judges.continuity)(&[ablation, refined])?;
                e[0] < e[1]
            }
        })
    }
}

impl Method for Topo {
    fn name(&self) -> &str {
        &self.name
    }
    fn needs_geodesics(&self) -> bool {
        true
    }
    /// The refined map; an error names the method as it was given (`topo:regions=163: ...`), so
    /// that a setting the pair cannot take is found on the command line.
    fn run(&self, pair: &PairInput<'_>) -> Result<MapOutput, PipelineError> {
        self.refine(pair)
            .map_err(|e| PipelineError::on(format!("method '{}'", self.name), e))
    }
}

impl Topo {
    fn refine(&self, pair: &PairInput<'_>) -> Result<MapOutput, PipelineError> {
        let (s1, s2) = (pair.shape1, pair.shape2);
        let (k2, k1) = (pair.init_fmap_12.nrows(), pair.init_fmap_12.ncols());
        let rp = RefinePair::new(
            &s1.basis,
            &s1.graph,
            s1.geodesics()?,
            &s2.basis,
            &s2.graph,
            s2.geodesics()?,
            k1,
            k2,
        )?;
        let mut options = self.options.clone();
        if self.data_weight > 0.0 {
            options.data = Some(DataTerm::from_descriptors(
                self.data_weight,
                &s1.basis,
                pair.descriptors.d1.as_ref(),
                k1,
                &s2.basis,
                pair.descriptors.d2.as_ref(),
                k2,
            )?);
        }
        if self.then_zoomout {
            crate::method::check_zoomout(k1, pair.options.zoomout_to)?;
        }
        let zoom = ZoomOutOptions::from_to(k1, pair.options.zoomout_to);
        // One refinement from the initial map (then ZoomOut, for `topo+zoomout`).
        let refine = |o: &RefineOptions| -> Result<MapOutput, PipelineError> {
            let r = refine_74(
                &rp,
                pair.init_fmap_12.as_ref(),
                self.rounds,
                self.regions,
                o,
            )?;
            Ok(if self.then_zoomout {
                zoomout_refine(r.fmap_12.as_ref(), &s1.basis, &s2.basis, &zoom)?.into()
            } else {
                r.into()
            })
        };
        let draws = if options.iterations > 0 {
            self.draws
        } else {
            1
        };
        let mut maps = Vec::with_capacity(draws + 1);
        for d in 0..draws as u64 {
            let mut o = options.clone();
            o.seed = options.seed.wrapping_mul(draws as u64).wrapping_add(d);
            maps.push(refine(&o)?);
        }
        // The map without the energy from the same start (with `pick` or several draws): `proj`'s
        // rounds for `topo` (none when `topo` has no iterations: it is `proj`), plain ZoomOut from
        // the initial map for `topo+zoomout`.
        let ablation: Option<MapOutput> = if self.pick == Pick::Off && draws == 1 {
            None
        } else if self.then_zoomout {
            Some(zoomout_refine(pair.init_fmap_12.as_ref(), &s1.basis, &s2.basis, &zoom)?.into())
        } else if options.iterations > 0 {
            let mut off = options.clone();
            off.iterations = 0;
            Some(refine(&off)?)
        } else {
            None
        };
        // [`Pick::Energy`]'s judge: the same regions for every candidate and every seed.
        let continuity = |maps: &[&[usize]]| -> Result<Vec<f64>, PipelineError> {
            let judge = RefineOptions {
                sampling: SeedSampling::Farthest,
                carrier: Carrier::Both,
                energy: MapEnergy::Persist,
                ..RefineOptions::default()
            };
            Ok(rp.continuity_of(maps, JUDGE_REGIONS, JUDGE_SEED, &judge)?)
        };
        let refined = if draws == 1 {
            maps.pop().expect("one draw")
        } else {
            let mut all: Vec<&[usize]> = maps.iter().map(|m| m.p2p_21.as_slice()).collect();
            if let Some(a) = &ablation {
                all.push(&a.p2p_21);
            }
            if self.pick == Pick::Energy {
                // The judge chooses among all the candidates at once (the first of equal energies).
                let e = continuity(&all)?;
                let best = (0..e.len()).fold(0, |b, i| if e[i] < e[b] { i } else { b });
                return if best == draws {
                    ablation
                        .ok_or_else(|| PipelineError::Invalid("internal error: no ablation".into()))
                } else {
                    Ok(maps.swap_remove(best))
                };
            }
            let best = tofu_topo::consensus::medoid(s1.mesh.vertices(), &all)?;
            if best == draws {
                // The map without the energy is the consensus: no pick is left to make.
                return ablation
                    .ok_or_else(|| PipelineError::Invalid("internal error: no ablation".into()));
            }
            maps.swap_remove(best)
        };
        // The pick compares the landmarks' wave-kernel-map columns (after the WKS ones): the WKS
        // is symmetric and cannot tell a map from its mirror image.
        let (d1, d2) = (pair.descriptors.d1.as_ref(), pair.descriptors.d2.as_ref());
        let wks = pair.options.descriptors.columns_per_block();
        let (d1, d2) = if d1.ncols() > wks {
            let q = d1.ncols() - wks;
            (d1.subcols(wks, q), d2.subcols(wks, q))
        } else {
            (d1, d2)
        };
        let residual = |p2p: &[usize]| descriptor_residual(p2p, d1, d2, &s2.basis.mass);
        // The orientation score over the operators of every descriptor (the WKS included: the
        // operators see the orientation whatever the symmetry of the function), at the initial
        // map's size; the operators are built on first use (only when the maps disagree).
        let operators = std::cell::RefCell::new(None);
        let orientation = |p2p: &[usize]| -> Result<f64, tofu_fmaps::FmapError> {
            let k = k1.min(k2);
            let mut ops = operators.borrow_mut();
            if ops.is_none() {
                let (d1, d2) = (pair.descriptors.d1.as_ref(), pair.descriptors.d2.as_ref());
                *ops = Some((
                    orientation_operators(&s1.mesh, &s1.basis, k, d1)?,
                    orientation_operators(&s2.mesh, &s2.basis, k, d2)?,
                ));
            }
            let (o1, o2) = ops.as_ref().expect("built above");
            let c = fmap_12_from_p2p_21(p2p, &s1.basis, &s2.basis, k, k)?;
            orientation_score(c.as_ref(), o1, o2)
        };
        let judges = Judges {
            residual: &residual,
            orientation: &orientation,
            continuity: &continuity,
        };
        let ablation = if self.pick == Pick::Off {
            None
        } else {
            ablation
        };
        match ablation {
            Some(a) if self.prefer_ablation(&s1.mesh, &a.p2p_21, &refined.p2p_21, &judges)? => {
                Ok(a)
            }
            _ => Ok(refined),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counts that would exhaust memory (the logs of every round, the maps of every draw) are
    /// refused when the method is built, naming the setting (issue 15: `topo:draws=1000000000`
    /// aborted on an 80 GB allocation, `topo:rounds=1000000000` on 184 GB, and
    /// `draws=18446744073709551615` overflowed `draws + 1`).
    #[test]
    fn counts_beyond_memory_are_refused_naming_the_setting() {
        let with = |rounds: usize, draws: usize| {
            let s = TopoSettings {
                rounds,
                draws,
                ..TopoSettings::default()
            };
            Topo::new("topo:x".into(), s).map(|_| ())
        };
        assert!(with(MAX_ROUNDS, MAX_DRAWS).is_ok());
        for (rounds, draws, want) in [
            (MAX_ROUNDS + 1, 1, "rounds=10001 is more than 10000"),
            (1_000_000_000, 1, "rounds=1000000000"),
            (1, MAX_DRAWS + 1, "draws=1001 is more than 1000"),
            (1, usize::MAX, "draws=18446744073709551615"),
            (0, 1, "rounds must be at least 1"),
        ] {
            let e = with(rounds, draws).unwrap_err().to_string();
            assert!(e.contains("method 'topo:x'") && e.contains(want), "{e}");
        }
    }

    /// The antipode of every vertex of `mesh` (the nearest vertex to `-x`).
    fn antipodes(mesh: &tofu_geometry::mesh::TriMesh) -> Vec<usize> {
        let v = mesh.vertices();
        let n = v.len();
        (0..n)
            .map(|i| {
                (0..n)
                    .min_by(|&a, &b| {
                        let d = |j: usize| (0..3).map(|t| (v[j][t] + v[i][t]).powi(2)).sum::<f64>();
                        d(a).total_cmp(&d(b))
                    })
                    .unwrap()
            })
            .collect()
    }

    /// Each pick on the four cases (same class or flipped, better or worse landmark residual).
    #[test]
    fn picks_decide_as_documented() {
        let mesh = tofu_geometry::shapes::icosphere(2);
        let n = mesh.vertices().len();
        let id: Vec<usize> = (0..n).collect();
        let mut near = id.clone();
        near.swap(0, 1); // neighbours-ish: moves one vertex, far below the class threshold
        let flipped = antipodes(&mesh);
        // The residual of a map: 0 for `id`, 1 otherwise, or the reverse.
        let id_best = |p: &[usize]| Ok(if p == id.as_slice() { 0.0 } else { 1.0 });
        let id_worst = |p: &[usize]| Ok(if p == id.as_slice() { 1.0 } else { 0.0 });
        let pick = |name: &str| {
            let pick = match name {
                "0" => Pick::Off,
                "1" => Pick::Residual,
                other => serde_json::from_value(serde_json::Value::String(other.into())).unwrap(),
            };
            let s = TopoSettings {
                pick,
                ..TopoSettings::default()
            };
            Topo::new(format!("topo:pick={name}"), s).unwrap()
        };
        // (pick, refined, residual, expected "keep the map without the energy (id)")
        type Res<'a> = &'a dyn Fn(&[usize]) -> Result<f64, tofu_fmaps::FmapError>;
        let cases: [(&str, &[usize], Res, bool); 18] = [
            ("0", &flipped, &id_best, false),
            ("1", &near, &id_best, true),
            ("1", &near, &id_worst, false),
            ("1", &flipped, &id_best, true),
            ("class", &near, &id_best, false),
            ("class", &flipped, &id_best, true),
            ("class", &flipped, &id_worst, true),
            ("flip", &near, &id_best, false),
            ("flip", &near, &id_worst, false),
            ("flip", &flipped, &id_best, true),
            ("flip", &flipped, &id_worst, false),
            ("0", &near, &id_best, false),
            // `orient` reads the orientation score, here minus the residual.
            ("orient", &near, &id_best, false),
            ("orient", &near, &id_worst, false),
            ("orient", &flipped, &id_best, true),
            ("orient", &flipped, &id_worst, false),
            ("energy", &near, &id_best, true),
            ("energy", &flipped, &id_worst, false),
        ];
        for (name, refined, residual, expected) in cases {
            let orientation = |p: &[usize]| residual(p).map(|r| -r);
            // `energy` reads the continuity energies, here the residuals.
            let continuity = |maps: &[&[usize]]| -> Result<Vec<f64>, PipelineError> {
                Ok(maps.iter().map(|p| residual(p).unwrap()).collect())
            };
            let judges = Judges {
                residual,
                orientation: &orientation,
                continuity: &continuity,
            };
            let got = pick(name)
                .prefer_ablation(&mesh, &id, refined, &judges)
                .unwrap();
            assert_eq!(got, expected, "pick={name}");
        }
    }

    /// Identical maps move nothing; sending every vertex to its antipode on a unit sphere (distance
    /// 2, far above 0.1 sqrt(4 pi)) moves everything; sending half of them moves half.
    #[test]
    fn moved_fraction_counts_far_moves() {
        let mesh = tofu_geometry::shapes::icosphere(2);
        let n = mesh.vertices().len();
        let antipode = antipodes(&mesh);
        let id: Vec<usize> = (0..n).collect();
        assert_eq!(moved_fraction(&mesh, &id, &id).unwrap(), 0.0);
        assert_eq!(moved_fraction(&mesh, &id, &antipode).unwrap(), 1.0);
        let half: Vec<usize> = (0..n)
            .map(|i| if i % 2 == 0 { antipode[i] } else { i })
            .collect();
        let f = moved_fraction(&mesh, &id, &half).unwrap();
        assert!((f - (n / 2 + n % 2) as f64 / n as f64).abs() < 1e-12, "{f}");
    }
}
