//! C1..C4 against the closed forms (9), (13)–(15), and the roots of (12).

use fmu_controller::{Design, Gains};
use nalgebra::Matrix3;

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

#[test]
fn gains_for_lambda_15_by_hand() {
    // m + m0 = 70 kg, S1 = 3.1e-3 m², S2 = 1.5e-3 m², b = 590, kl = 125000.
    let g = Gains::from_lambda(15.0, &Design::PAPER);
    // C1 = −1.5/3.1
    assert!(close(g.c1, -0.483_870_967_741_935_5, 1e-13), "{g:?}");
    // C2 = (3·15·70 − 590)/3.1e-3 = 2560/0.0031
    assert!(close(g.c2, 825_806.451_612_903_2, 1e-13), "{g:?}");
    // C3 = (3·225·70 − 125000)/3.1e-3 = −77750/0.0031: negative for λ = 15
    assert!(close(g.c3, -25_080_645.161_290_32, 1e-13), "{g:?}");
    // C4 = +15³·70/3.1e-3 = 236250/0.0031 (sign corrected, > 0)
    assert!(close(g.c4, 76_209_677.419_354_84, 1e-13), "{g:?}");
}

#[test]
fn gains_for_lambda_90_by_hand() {
    let g = Gains::from_lambda(90.0, &Design::PAPER);
    assert!(close(g.c1, -0.483_870_967_741_935_5, 1e-13), "{g:?}");
    // (3·90·70 − 590)/0.0031 = 18310/0.0031
    assert!(close(g.c2, 5_906_451.612_903_226, 1e-13), "{g:?}");
    // (3·8100·70 − 125000)/0.0031 = 1576000/0.0031
    assert!(close(g.c3, 508_387_096.774_193_5, 1e-13), "{g:?}");
    // 729000·70/0.0031 = 51030000/0.0031
    assert!(close(g.c4, 16_461_290_322.580_645, 1e-13), "{g:?}");
    assert!(g.c4 / g.c3 > 0.0, "eq. (20) holds for λ = 90");
}

#[test]
fn realizability_bound_21() {
    // sqrt(125000/(3·70)) = sqrt(595.238…) = 24.397…
    let l = Design::PAPER.lambda_min();
    assert!((l - 24.397_501_823_713_33).abs() < 1e-9, "{l}");
    // C3 changes sign exactly there.
    let d = Design::PAPER;
    assert!(Gains::from_lambda(l * (1.0 - 1e-9), &d).c3 < 0.0);
    assert!(Gains::from_lambda(l * (1.0 + 1e-9), &d).c3 > 0.0);
}

/// Roots of s³ + a2 s² + a1 s + a0 as the eigenvalues of its companion matrix.
fn roots(a: [f64; 3]) -> Vec<(f64, f64)> {
    let [a2, a1, a0] = a;
    let c = Matrix3::new(-a2, -a1, -a0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    c.complex_eigenvalues()
        .iter()
        .map(|z| (z.re, z.im))
        .collect()
}

#[test]
fn polynomial_12_has_a_triple_root_at_minus_lambda() {
    for lambda in [15.0, 24.0, 90.0, 200.0] {
        let d = Design::PAPER;
        let g = Gains::from_lambda(lambda, &d);
        let r = roots(g.characteristic_polynomial(&d));
        assert_eq!(r.len(), 3);
        for (re, im) in &r {
            // A triple root is ill-conditioned: eigenvalues scatter by ~eps^(1/3)·λ.
            assert!(
                (re + lambda).abs() < 1e-4 * lambda && im.abs() < 1e-4 * lambda,
                "λ = {lambda}: root {re} + {im}i"
            );
        }
        // Their mean is exact to rounding (trace of the companion matrix).
        let mean = r.iter().map(|(re, _)| re).sum::<f64>() / 3.0;
        assert!((mean + lambda).abs() < 1e-9 * lambda, "{mean}");
    }
}

#[test]
fn the_printed_negative_c4_would_be_unstable() {
    // With the sign of (15) as printed, (12) has a root in the right half-plane.
    let d = Design::PAPER;
    let mut g = Gains::from_lambda(90.0, &d);
    g.c4 = -g.c4;
    let r = roots(g.characteristic_polynomial(&d));
    assert!(r.iter().any(|(re, _)| *re > 0.0), "{r:?}");
}
