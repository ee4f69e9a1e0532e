//! The identification reference cases A1–A3, B1–B3, C1–C3, D1, E1–E2 (tests/data/README.md):
//! same data and settings as the independent reference; poles, singular values, order selection
//! and FRF errors compared with its numbers.

use avc_ident::lti::{Domain, StateSpace};
use avc_ident::subspace::fit::relative_errors;
use avc_ident::subspace::order::{select_order, DEFAULT_REL_TOL};
use avc_ident::subspace::{
    identify_continuous, identify_discrete, identify_equidistant, ContinuousOptions, Feedthrough,
    FrfData, Identified, Options, Order, Stability,
};
use faer::Mat;
use num_complex::Complex64;
use serde_json::Value;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data");

/// First column (frequency or k) and the complex matrices `<prefix>ij_re/_im`, p x m.
fn load_frf(file: &str, prefix: &str, p: usize, m: usize) -> (Vec<f64>, Vec<Mat<Complex64>>) {
    let text = std::fs::read_to_string(format!("{DATA}/{file}")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: String| header.iter().position(|h| *h == name).unwrap();
    let idx: Vec<Vec<(usize, usize)>> = (0..p)
        .map(|i| {
            (0..m)
                .map(|j| {
                    let base = format!("{prefix}{}{}", i + 1, j + 1);
                    (col(format!("{base}_re")), col(format!("{base}_im")))
                })
                .collect()
        })
        .collect();
    let mut f = Vec::new();
    let mut g = Vec::new();
    for l in lines {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        f.push(v[0]);
        g.push(Mat::from_fn(p, m, |i, j| {
            Complex64::new(v[idx[i][j].0], v[idx[i][j].1])
        }));
    }
    (f, g)
}

fn reference() -> Value {
    let text = std::fs::read_to_string(format!("{DATA}/ident_reference_trimmed.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn ref_poles(case: &Value) -> Vec<Complex64> {
    let re = floats(&case["eig"]["re"]);
    let im = floats(&case["eig"]["im"]);
    re.iter()
        .zip(&im)
        .map(|(&a, &b)| Complex64::new(a, b))
        .collect()
}

/// Largest relative distance from each reference pole to the nearest identified pole (and the
/// counts agree).
fn pole_distance(model: &StateSpace, reference: &[Complex64]) -> f64 {
    let ours = model.poles().unwrap();
    assert_eq!(ours.len(), reference.len());
    reference
        .iter()
        .map(|r| {
            ours.iter()
                .map(|o| (o - r).norm() / r.norm())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Checks shared by all cases: poles, order rule, and the FRF error against the truth.
fn check_case(
    name: &str,
    id: &Identified,
    truth: &[Mat<Complex64>],
    fit_freqs: &[f64],
    pole_tol: f64,
    exact: bool,
) {
    let r = reference();
    let case = &r[name];
    let d = pole_distance(&id.model, &ref_poles(case));
    assert!(d < pole_tol, "{name}: pole distance {d:e}");
    // The reference applies the rule to the first 3 n singular values.
    let ref_order = case["order_largest_gap_reltol0.1"].as_u64().unwrap() as usize;
    let listed = case["sv"].as_array().unwrap().len();
    assert_eq!(
        select_order(&id.singular_values[..listed], DEFAULT_REL_TOL, id.floor),
        Some(ref_order),
        "{name}: order rule"
    );
    let gh = id.model.freqresp(fit_freqs).unwrap();
    let err = relative_errors(truth, &gh).overall;
    let ref_err = case["rel_frf_err_vs_truth"].as_f64().unwrap();
    if exact {
        assert!(err < 1e-9, "{name}: FRF error {err:e}");
    } else {
        assert!(
            rel(err, ref_err) < 1e-6,
            "{name}: FRF error {err:e} vs {ref_err:e}"
        );
    }
    println!("{name}: pole distance {d:.2e}, FRF error {err:.3e} (reference {ref_err:.3e})");
}

/// Singular values: relative agreement of the values above `floor * sigma_1`.
fn check_sv(name: &str, id: &Identified, floor: f64, tol: f64) {
    let r = reference();
    let sv_ref = floats(&r[name]["sv"]);
    assert!(id.singular_values.len() >= sv_ref.len(), "{name}");
    for (k, (a, b)) in id.singular_values.iter().zip(&sv_ref).enumerate() {
        if *b > floor * sv_ref[0] {
            assert!(rel(*a, *b) < tol, "{name}: sigma_{} {a:e} vs {b:e}", k + 1);
        }
    }
}

fn ct_opts(n: usize, q: usize, feedthrough: Feedthrough) -> ContinuousOptions {
    ContinuousOptions {
        common: Options {
            order: Order::Fixed(n),
            q: Some(q),
            feedthrough,
            stability: Stability::Reflect,
        },
        alpha: None,
    }
}

fn plant_case(name: &str, prefix: &str, pole_tol: f64, exact: bool) {
    let (f, g) = load_frf("ident_appA_plant_ct_frf.csv", prefix, 1, 3);
    let (_, truth) = load_frf("ident_appA_plant_ct_frf.csv", "G", 1, 3);
    let data = FrfData {
        freqs_hz: &f,
        g: &g,
        weights: None,
    };
    let id = identify_continuous(&data, &ct_opts(6, 24, Feedthrough::Zero)).unwrap();
    assert_eq!(id.model.domain(), Domain::Continuous);
    assert!(id.model.d().col_iter().all(|c| c.iter().all(|&x| x == 0.0)));
    check_case(name, &id, &truth, &f, pole_tol, exact);
    check_sv(name, &id, 1e-12, 1e-10);
}

#[test]
fn a1_plant_exact() {
    plant_case("A1_exact", "G", 1e-9, true);
}

#[test]
fn a2_plant_noise_1pct() {
    plant_case("A2_noise1pct", "N1_", 1e-8, false);
}

#[test]
fn a3_plant_noise_5pct() {
    plant_case("A3_noise5pct", "N5_", 1e-8, false);
}

/// The ZOH(500 µs) Appendix-A plant of models.json.
fn zoh_plant() -> StateSpace {
    let text = std::fs::read_to_string(format!("{DATA}/models.json")).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    let m = &v["appendix_a_plant_zoh_500us"];
    let mat = |key: &str| {
        let rows: Vec<Vec<f64>> = m[key].as_array().unwrap().iter().map(floats).collect();
        Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
    };
    let b_key = m
        .as_object()
        .unwrap()
        .keys()
        .find(|k| k.starts_with('B'))
        .unwrap()
        .clone();
    StateSpace::with_default_names(
        Domain::Discrete {
            ts: m["Ts"].as_f64().unwrap(),
        },
        mat("A"),
        mat(&b_key),
        mat("C"),
        mat("D"),
    )
    .unwrap()
}

const TS: f64 = 500e-6;

fn dt_grid() -> Vec<f64> {
    (0..=8000).map(|k| 0.125 * k as f64).collect()
}

fn dt_opts(n: usize, q: usize) -> Options {
    Options {
        order: Order::Fixed(n),
        q: Some(q),
        feedthrough: Feedthrough::Estimate,
        stability: Stability::Reflect,
    }
}

#[test]
fn b1_idft_exact() {
    let f = dt_grid();
    let g = zoh_plant().freqresp(&f).unwrap();
    let data = FrfData {
        freqs_hz: &f,
        g: &g,
        weights: None,
    };
    let id = identify_equidistant(&data, TS, Some(2000), &dt_opts(6, 48)).unwrap();
    check_case("B1_idft_exact", &id, &g, &f, 1e-9, true);
    check_sv("B1_idft_exact", &id, 1e-12, 1e-10);
}

#[test]
fn b2_idft_noise_1pct() {
    let (k, g) = load_frf("ident_appA_plant_dt_frf_noise1pct.csv", "G", 1, 3);
    let f: Vec<f64> = k.iter().map(|k| 0.125 * k).collect();
    let truth = zoh_plant().freqresp(&f).unwrap();
    let data = FrfData {
        freqs_hz: &f,
        g: &g,
        weights: None,
    };
    let id = identify_equidistant(&data, TS, Some(2000), &dt_opts(6, 48)).unwrap();
    check_case("B2_idft_noise1pct", &id, &truth, &f, 1e-8, false);
    check_sv("B2_idft_noise1pct", &id, 0.0, 1e-8);
}

#[test]
fn b3_alg2_discrete_0_250hz() {
    let f: Vec<f64> = dt_grid().into_iter().take(2001).collect();
    let g = zoh_plant().freqresp(&f).unwrap();
    let data = FrfData {
        freqs_hz: &f,
        g: &g,
        weights: None,
    };
    let id = identify_discrete(&data, TS, &dt_opts(6, 24)).unwrap();
    // cond(W) = 6e15 here: the singular values are implementation-dependent, the poles are not.
    check_case("B3_alg2_dt_0_250Hz_exact", &id, &g, &f, 1e-9, true);
    // The fit holds on the whole circle, not only on the fitted band.
    let full = dt_grid();
    let err = relative_errors(
        &zoh_plant().freqresp(&full).unwrap(),
        &id.model.freqresp(&full).unwrap(),
    )
    .overall;
    assert!(err < 1e-9, "full-circle error {err:e}");
}

fn s12_case(name: &str, prefix: &str, pole_tol: f64, exact: bool) -> Identified {
    let (f, g) = load_frf("ident_S12_frf.csv", prefix, 1, 1);
    let (_, truth) = load_frf("ident_S12_frf.csv", "G", 1, 1);
    let data = FrfData {
        freqs_hz: &f,
        g: &g,
        weights: None,
    };
    let id = identify_continuous(&data, &ct_opts(12, 48, Feedthrough::Zero)).unwrap();
    check_case(name, &id, &truth, &f, pole_tol, exact);
    id
}

#[test]
fn c1_s12_exact() {
    let id = s12_case("C1_exact", "G", 1e-9, true);
    check_sv("C1_exact", &id, 1e-12, 1e-10);
}

#[test]
fn c2_s12_noise_1pct() {
    let id = s12_case("C2_noise1pct", "N1_", 1e-8, false);
    check_sv("C2_noise1pct", &id, 0.0, 1e-8);
}

#[test]
fn c3_s12_noise_5pct() {
    let id = s12_case("C3_noise5pct", "N5_", 1e-8, false);
    check_sv("C3_noise5pct", &id, 0.0, 1e-8);
}

#[test]
fn d1_beam_truncated_plant() {
    let (f, g) = load_frf("ident_beam_frf.csv", "G", 1, 3);
    let data = FrfData {
        freqs_hz: &f,
        g: &g,
        weights: None,
    };
    for (name, ft) in [
        ("D1_beam_plant6_0_250Hz_estD=False", Feedthrough::Zero),
        ("D1_beam_plant6_0_250Hz_estD=True", Feedthrough::Estimate),
    ] {
        let id = identify_continuous(&data, &ct_opts(6, 24, ft)).unwrap();
        // Modes 4-8 are truncated, so this is a noisy-like case: compare with the reference.
        check_case(name, &id, &g, &f, 1e-8, false);
        // Exact data: the tail below 1e-6 sigma_1 is round-off dominated.
        check_sv(name, &id, 1e-6, 1e-8);
    }
}

fn mimo_case(name: &str, prefix: &str, pole_tol: f64, exact: bool) {
    let (f, g) = load_frf("ident_mimo_E_frf.csv", prefix, 2, 3);
    let (_, truth) = load_frf("ident_mimo_E_frf.csv", "G", 2, 3);
    let data = FrfData {
        freqs_hz: &f,
        g: &g,
        weights: None,
    };
    let id = identify_continuous(&data, &ct_opts(8, 32, Feedthrough::Estimate)).unwrap();
    check_case(name, &id, &truth, &f, pole_tol, exact);
    check_sv(name, &id, if exact { 1e-12 } else { 0.0 }, 1e-8);
}

#[test]
fn e1_mimo_exact() {
    mimo_case("E1_mimo_exact", "G", 1e-9, true);
}

#[test]
fn e2_mimo_noise_1pct() {
    mimo_case("E2_mimo_noise1pct", "N1_", 1e-8, false);
}

/// `G + eta rms_k|G_ij| (n1 + j n2) / sqrt(2)`, n1, n2 standard normal (REFERENCE.md §2 noise
/// model), seeded.
fn add_noise(g: &[Mat<Complex64>], eta: f64, seed: u64) -> Vec<Mat<Complex64>> {
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (p, m) = (g[0].nrows(), g[0].ncols());
    let rms = Mat::<f64>::from_fn(p, m, |i, j| {
        (g.iter().map(|gk| gk[(i, j)].norm_sqr()).sum::<f64>() / g.len() as f64).sqrt()
    });
    g.iter()
        .map(|gk| {
            Mat::from_fn(p, m, |i, j| {
                let n1: f64 = StandardNormal.sample(&mut rng);
                let n2: f64 = StandardNormal.sample(&mut rng);
                gk[(i, j)] + Complex64::new(n1, n2) * (eta * rms[(i, j)] / 2f64.sqrt())
            })
        })
        .collect()
}

/// Issue 4: 1 % complex noise on the exact App. A plant FRF, 20 seeds, default settings
/// (q = 4n, alpha = omega_max / 3, D = 0, reflect): natural frequencies within 0.5 %, damping
/// within 10 % of the truth.
#[test]
fn plant_noise_1pct_twenty_seeds() {
    let (f, g) = load_frf("ident_appA_plant_ct_frf.csv", "G", 1, 3);
    let r = reference();
    let f_true = floats(&r["true_modes"]["appendix_a_plant"]["f_hz"]);
    let z_true = floats(&r["true_modes"]["appendix_a_plant"]["zeta"]);
    let opts = ContinuousOptions {
        common: Options {
            order: Order::Fixed(6),
            q: None,
            feedthrough: Feedthrough::Zero,
            stability: Stability::Reflect,
        },
        alpha: None,
    };
    let (mut worst_f, mut worst_z) = (0.0f64, 0.0f64);
    for seed in 0..20 {
        let noisy = add_noise(&g, 0.01, seed);
        let data = FrfData {
            freqs_hz: &f,
            g: &noisy,
            weights: None,
        };
        let id = identify_continuous(&data, &opts).unwrap();
        let modes = id.model.modes().unwrap();
        assert_eq!(modes.len(), 3, "seed {seed}");
        for (k, md) in modes.iter().enumerate() {
            worst_f = worst_f.max(rel(md.freq_hz, f_true[k]));
            worst_z = worst_z.max(rel(md.zeta, z_true[k]));
        }
    }
    println!("20 seeds: worst frequency error {worst_f:.2e}, worst damping error {worst_z:.2e}");
    assert!(worst_f < 0.005 && worst_z < 0.10);
}

/// `Order::Auto` through the API finds the reference's order on the noisy cases.
#[test]
fn auto_order_on_noisy_cases() {
    let auto = |q: usize, feedthrough: Feedthrough| ContinuousOptions {
        common: Options {
            order: Order::Auto {
                rel_tol: DEFAULT_REL_TOL,
            },
            q: Some(q),
            feedthrough,
            stability: Stability::Reflect,
        },
        alpha: None,
    };
    let cases = [
        (
            "ident_appA_plant_ct_frf.csv",
            1,
            3,
            24,
            Feedthrough::Zero,
            6,
        ),
        ("ident_S12_frf.csv", 1, 1, 48, Feedthrough::Zero, 11),
        ("ident_mimo_E_frf.csv", 2, 3, 32, Feedthrough::Estimate, 8),
    ];
    for (file, p, m, q, ft, expected) in cases {
        let (f, g) = load_frf(file, "N1_", p, m);
        let data = FrfData {
            freqs_hz: &f,
            g: &g,
            weights: None,
        };
        let id = identify_continuous(&data, &auto(q, ft)).unwrap();
        assert_eq!(id.order, expected, "{file}");
    }
}

/// D2: Welch H1 (K = 60) of the beam, lines 1..6400 (0.125..800 Hz), n = 10, q = 48; velocity
/// with D = 0, acceleration with D free. Compared with the reference's error against the data.
#[test]
fn d2_beam_welch_h1() {
    for (name, prefix, ft) in [
        ("D2_beam_H1v_n10_6400lines", "V", Feedthrough::Zero),
        ("D2_beam_H1a_n10_6400lines", "A", Feedthrough::Estimate),
    ] {
        let (f, g) = load_frf("welch_full60_h1_trimmed.csv", prefix, 1, 1);
        let (f, g) = (&f[1..], &g[1..]);
        let data = FrfData {
            freqs_hz: f,
            g,
            weights: None,
        };
        let id = identify_continuous(&data, &ct_opts(10, 48, ft)).unwrap();
        let r = reference();
        let d = pole_distance(&id.model, &ref_poles(&r[name]));
        assert!(d < 1e-8, "{name}: pole distance {d:e}");
        let err = relative_errors(g, &id.model.freqresp(f).unwrap()).overall;
        let ref_err = r[name]["rel_frf_err_vs_data"].as_f64().unwrap();
        assert!(rel(err, ref_err) < 1e-6, "{name}: {err:e} vs {ref_err:e}");
        println!("{name}: pole distance {d:.2e}, FRF error vs data {err:.4e}");
    }
}

/// D3: multi-reference H1 (V1, V2, F -> v_tip), lines 1..2000 (0.125..250 Hz), n = 6, D = 0.
#[test]
fn d3_beam_multireference_h1() {
    let name = "D3_beam_plant6_from_multiref_H1_0_250Hz";
    let (f, g) = load_frf("welch_mimo_full60_h1.csv", "H1_", 1, 3);
    let (_, truth) = load_frf("welch_mimo_full60_h1.csv", "G", 1, 3);
    let data = FrfData {
        freqs_hz: &f[1..],
        g: &g[1..],
        weights: None,
    };
    let id = identify_continuous(&data, &ct_opts(6, 24, Feedthrough::Zero)).unwrap();
    check_case(name, &id, &truth[1..], &f[1..], 1e-8, false);
}
