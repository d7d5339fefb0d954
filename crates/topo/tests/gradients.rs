//! The chain-rule gradient dE/da = Phi^T dE/df of every diagram energy, against central finite
//! differences of E(a) = F(P_{Phi a}) at generic coefficients.

mod common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tofu_persistence::filtration::PersistenceOptions;
use tofu_topo::energy::DiagramEnergy;
use tofu_topo::spectral::SpectralFunction;

fn energy_at(sf: &mut SpectralFunction, e: &DiagramEnergy, a: &[f64]) -> f64 {
    let d = sf.diagram(a).unwrap();
    e.evaluate(&d).unwrap().0
}

/// The HKS's coefficients with every one perturbed a little: a generic point.
fn generic_point(sf: &SpectralFunction, fx: &common::Fixture, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut a = sf.project(&fx.hks).unwrap();
    for c in a.iter_mut() {
        *c += rng.random_range(-0.05..0.05);
    }
    a
}

fn check(e: &DiagramEnergy, seed: u64) {
    let fx = common::fixture(3, 5, 11, 30);
    check_on(&fx, e, seed);
}

fn check_on(fx: &common::Fixture, e: &DiagramEnergy, seed: u64) {
    let k = 20;
    let mut sf =
        SpectralFunction::new(&fx.graph, &fx.basis, k, PersistenceOptions::default()).unwrap();
    let a = generic_point(&sf, fx, seed);
    let d = sf.diagram(&a).unwrap();
    let (_, g) = e.evaluate(&d).unwrap();
    let mut grad = vec![0.0; k];
    sf.pull_back(&g, &mut grad);
    let h = 1e-7;
    let mut max_err: f64 = 0.0;
    let scale = grad.iter().fold(1e-12f64, |m, v| m.max(v.abs()));
    for j in 0..k {
        let mut ap = a.clone();
        ap[j] += h;
        let mut am = a.clone();
        am[j] -= h;
        let fd = (energy_at(&mut sf, e, &ap) - energy_at(&mut sf, e, &am)) / (2.0 * h);
        max_err = max_err.max((fd - grad[j]).abs());
    }
    assert!(
        max_err <= 1e-5 * scale.max(1.0),
        "{}: max |fd - grad| = {max_err:e} (gradient scale {scale:e})",
        e.name()
    );
    assert!(
        scale > 1e-9,
        "{}: the gradient is zero at a generic point",
        e.name()
    );
}

#[test]
fn pers_gradient_matches_finite_differences() {
    for seed in 0..3 {
        check(&DiagramEnergy::Pers { keep: 1 }, seed);
    }
}

#[test]
fn wasserstein_gradient_matches_finite_differences() {
    let target = vec![[3.0, 0.5], [2.0, 1.5], [1.8, 1.0]];
    for seed in 0..3 {
        check(
            &DiagramEnergy::Wasserstein2 {
                target: target.clone(),
            },
            seed,
        );
    }
}

#[test]
fn bottleneck_gradient_matches_finite_differences() {
    // The target is the diagram of the function itself at the point of the check with its most
    // persistent point moved, so the critical pair is a point-point pair that depends on the
    // function (a target point matched to the diagonal gives a zero gradient, correctly, but tests
    // nothing). Once the birth, once the death realises the L-infinity cost.
    let fx = common::fixture(3, 5, 11, 30);
    for (seed, coordinate) in [(0u64, 0usize), (1, 1), (2, 0)] {
        let mut sf =
            SpectralFunction::new(&fx.graph, &fx.basis, 20, PersistenceOptions::default()).unwrap();
        let a = generic_point(&sf, &fx, seed);
        let d = sf.diagram(&a).unwrap();
        let mut target = d.coordinates();
        let shift = 0.2 * d.points[0].persistence();
        target[0][coordinate] += if coordinate == 0 { shift } else { -shift };
        check_on(&fx, &DiagramEnergy::Bottleneck { target }, seed);
    }
}

#[test]
fn length_mismatch_is_an_error() {
    let fx = common::fixture(2, 3, 1, 10);
    let mut sf =
        SpectralFunction::new(&fx.graph, &fx.basis, 10, PersistenceOptions::default()).unwrap();
    assert!(sf.diagram(&[0.0; 3]).is_err());
    assert!(sf.project(&[0.0; 5]).is_err());
    assert!(
        SpectralFunction::new(&fx.graph, &fx.basis, 11, PersistenceOptions::default()).is_err()
    );
}
