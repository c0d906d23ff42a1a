//! `whirl branch`: the harmonic-balance branch of the Jeffcott rotor in its
//! ring (files, the two turning points at the closed form's speeds), bad
//! input (exit 2, one line naming what and why), and a branch that stops
//! early (exit 1 with the converged part written).

use crate::common::{example, read_json, whirl, TempDir};

fn ring() -> String {
    example("sweeps/jeffcott_ring.toml").display().to_string()
}

/// The branch's files and its folds: the full rub's jump-down speed and
/// the unstable full rub's return to the ring, where the closed form
/// R²[(1 − η² + κ(1 − 1/R))² + (2ζη + μκ(1 − 1/R))²] = (εη²)² (κ = 5,
/// μ = 0.1, ζ = 0.1, ε = 0.5) turns: η = 2.13398 and 1.38501 of the
/// example's ω_n = 930.76 rpm (the library test bisects them), 1e-3 here
/// for ω_n's rounding in the example's header.
#[test]
fn jeffcott_ring_branch_writes_its_files_and_folds() {
    let out = TempDir::new("branch");
    let o = out.path().display().to_string();
    let run = whirl([
        "branch",
        &ring(),
        "--param",
        "speed.rpm=465:2800",
        "--out",
        &o,
        "--csv",
        "--plots",
    ]);
    run.expect_ok();
    for f in [
        "branch.parquet",
        "branch.csv",
        "branch.png",
        "branch.svg",
        "summary.json",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let s = read_json(&out.join("summary.json"));
    assert_eq!(s["stop"], "range_end");
    assert_eq!(s["stability"], true);
    let folds: Vec<f64> = s["bifurcations"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|b| b["kind"] == "fold")
        .map(|b| b["parameter"].as_f64().unwrap())
        .collect();
    assert_eq!(folds.len(), 2, "{s}");
    let wn = 930.76;
    for (f, eta) in folds.iter().zip([2.133_981, 1.385_01]) {
        assert!(
            (f / wn - eta).abs() < 1e-3 * eta,
            "fold at {f} rpm = η {} vs {eta}",
            f / wn
        );
    }
    let csv = std::fs::read_to_string(out.join("branch.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in [
        "speed.rpm",
        "stability",
        "rotor.n2.y.max_abs",
        "ring.contact_fraction",
        "residual",
    ] {
        assert!(
            header.split(',').any(|c| c == col),
            "column {col} missing: {header}"
        );
    }
}

/// Bad input: exit 2, one line naming the field and the reason, no files.
#[test]
fn bad_branch_input_exits_2_naming_it() {
    let out = TempDir::new("branch_bad");
    let o = out.path().display().to_string();
    let case3 = example("rub_forms/case3.toml").display().to_string();
    let lankarani = example("rub_forms/annular_c1.toml").display().to_string();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec![&case3, "--param", "speed.rpm=500:3000"],
            vec!["unbalance[0]", "not periodic"],
        ),
        (
            vec![&lankarani, "--param", "speed.rpm=500:500"],
            vec!["--param", "zero length"],
        ),
        (
            vec![&lankarani, "--param", "contact[0].name=1:2"],
            vec!["contact[0].name", "not a numeric field"],
        ),
        (
            vec![&lankarani, "--param", "speed.rpm=-5:300"],
            vec!["--param", "above zero"],
        ),
        (
            vec![
                &lankarani,
                "--param",
                "speed.rpm=500:3000",
                "--subharmonic",
                "0",
            ],
            vec!["--subharmonic", "≥ 1"],
        ),
        (
            vec![
                &lankarani,
                "--param",
                "speed.rpm=500:3000",
                "--harmonics",
                "0",
            ],
            vec!["--harmonics", "≥ 1"],
        ),
        (
            vec![
                &lankarani,
                "--param",
                "speed.rpm=500:3000",
                "--harmonics",
                "100000",
            ],
            vec!["harmonics", "unknowns", "MB"],
        ),
        (
            vec![
                &lankarani,
                "--param",
                "speed.rpm=500:3000",
                "--samples",
                "7",
            ],
            vec!["samples", "even"],
        ),
        (
            vec![&lankarani, "--param", "speed.rpm=a:b"],
            vec!["--param", "not a finite number"],
        ),
    ];
    for (args, needles) in cases {
        let mut all = vec!["branch"];
        all.extend(args);
        all.extend(["--out", &o]);
        let run = whirl(&all);
        let line = run.expect_bad_input().to_string();
        for n in needles {
            assert!(
                line.contains(n),
                "`{}`: `{n}` missing from {line}",
                run.cmdline
            );
        }
        assert!(
            !out.join("summary.json").exists(),
            "`{}` wrote files",
            run.cmdline
        );
    }
}

/// Elements with a history, a state as spin or a frequency not periodic
/// in the orbit's period are refused, each with its name and the reason.
#[test]
fn elements_harmonic_balance_cannot_treat_are_refused() {
    let out = TempDir::new("branch_refused");
    let o = out.path().display().to_string();
    for (model, needles) in [
        ("drive/sommerfeld.toml", vec!["`drive`", "spin is a state"]),
        (
            "rotor_casing_nes/absorber.toml",
            vec!["`nes`", "mass matrix varies"],
        ),
        (
            "ball_bearing/varying_compliance_s1.toml",
            vec!["`S1`", "balls pass at 5.503650"],
        ),
        (
            "backup_bearing/greased.toml",
            vec!["harmonic balance cannot treat", "latched"],
        ),
    ] {
        let m = example(model).display().to_string();
        let run = whirl(["branch", &m, "--param", "speed.rpm=100:2000", "--out", &o]);
        let line = run.expect_bad_input().to_string();
        for n in needles {
            assert!(line.contains(n), "{model}: `{n}` missing from {line}");
        }
    }
}

/// A branch that cannot go on (paper 002's loose pedestal at the speed
/// where it first reaches its stop) exits 1 with what converged written
/// and the diagnosis in summary.json.
#[test]
fn a_branch_that_stops_early_keeps_its_points() {
    let out = TempDir::new("branch_stop");
    let o = out.path().display().to_string();
    let model = example("rotor_casing_nes/looseness.toml")
        .display()
        .to_string();
    let run = whirl([
        "branch",
        &model,
        "--param",
        "speed.rad_s=100:300",
        "--out",
        &o,
    ]);
    run.expect_code(1);
    let s = read_json(&out.join("summary.json"));
    assert_eq!(s["stop"], "step_floor");
    assert!(s["points"].as_u64().unwrap() > 5);
    assert!(s["diagnosis"].as_str().unwrap().contains("no convergence"));
    assert!(out.join("branch.parquet").exists());
}

/// A branch in a model field by its dotted path: the lumped Jeffcott ring
/// (`examples/hb/jeffcott_ring_lumped.toml`, η = 1.5, e = 0.05 mm)
/// continued in `contact[0].clearance` from 0.2 mm down: the free orbit
/// R = eη²/√((1 − η²)² + (2ζη)²) = 87.515 µm meets the ring when the
/// clearance falls to it, where the branch turns onto the full rub (a
/// fold at that clearance, 1e-4: the library test checks every point
/// against the closed form). The parameter column is the path, in the
/// file's unit, and there is no rad/s column.
#[test]
fn field_branch_in_the_clearance() {
    let out = TempDir::new("branch_field");
    let o = out.path().display().to_string();
    let model = example("hb/jeffcott_ring_lumped.toml")
        .display()
        .to_string();
    whirl([
        "branch",
        &model,
        "--param",
        "contact[0].clearance=2e-4:0.5e-4",
        "--out",
        &o,
        "--csv",
    ])
    .expect_ok();
    let s = read_json(&out.join("summary.json"));
    assert_eq!(s["parameter"]["unit"], "(model-file unit)");
    let (eta, zeta, e) = (1.5f64, 0.1f64, 0.5e-4f64);
    let touch = e * eta * eta / ((1.0 - eta * eta).powi(2) + (2.0 * zeta * eta).powi(2)).sqrt();
    let folds: Vec<f64> = s["bifurcations"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|b| b["kind"] == "fold")
        .map(|b| b["parameter"].as_f64().unwrap())
        .collect();
    assert!(
        folds.iter().any(|f| (f - touch).abs() < 1e-4 * touch),
        "no fold at the touch {touch:e}: {folds:?}"
    );
    let csv = std::fs::read_to_string(out.join("branch.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("contact[0].clearance,"), "{header}");
    assert!(!header.contains("lambda_rad_s"), "{header}");
}

/// `--orbits`: where the lumped Jeffcott rotor's branch passes Ω = 300 rad/s
/// (η = 1.5) it is solved there, once per passage: the three coexisting
/// orbits between the folds, each with the closed form's radius (1e-6
/// relative, the bound of the library's branch test: the orbits are
/// circular, so exact at any H) — the stable no-contact orbit
/// εη²/√((1 − η²)² + (2ζη)²) = 0.875 c, and the stable (larger) and
/// unstable (smaller) full rub, the two roots R > 1 of
/// R²[(1 − η² + κ(1 − 1/R))² + (2ζη + μκ(1 − 1/R))²] = (εη²)² (κ = 5,
/// μ = 0.1, ζ = 0.1, ε = 0.5). With `--overlay` a transient sweep store is
/// drawn over the branch figure, and `--report` writes the page with the
/// orbits' table; a directory that is not a sweep store is bad input.
#[test]
fn orbits_at_a_speed_are_the_closed_form_full_rub_orbits() {
    let dir = TempDir::new("branch_orbits");
    std::fs::create_dir_all(dir.path()).unwrap();
    // the lumped example with a [solver], for the sweep store
    let src = std::fs::read_to_string(example("hb/jeffcott_ring_lumped.toml")).unwrap();
    let model = dir.join("ring.toml");
    std::fs::write(
        &model,
        format!("{src}\n[solver]\nmethod = \"rk4\"\ndt = 2.0e-5\nt_end = 1.0\n"),
    )
    .unwrap();
    let model = model.display().to_string();
    let store = dir.join("sweep").display().to_string();
    whirl([
        "sweep",
        &model,
        "--set",
        "speed.rad_s=100:500:5",
        "--discard-revs",
        "40",
        "--record-revs",
        "10",
        "--out",
        &store,
        "--quiet",
    ])
    .expect_ok();
    let out = dir.join("branch").display().to_string();
    whirl([
        "branch",
        &model,
        "--param",
        "speed.rad_s=60:600",
        "--orbits",
        "300",
        "--overlay",
        &store,
        "--report",
        "--csv",
        "--out",
        &out,
    ])
    .expect_ok();
    let out = std::path::PathBuf::from(out);
    for f in [
        "orbits.parquet",
        "orbits.csv",
        "orbits.svg",
        "branch.svg",
        "report.html",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let s = read_json(&out.join("summary.json"));
    let orbits = s["orbits"].as_array().unwrap();
    assert_eq!(orbits.len(), 3, "{s}");
    // the closed form's roots R > 1 (in clearances), by bisection
    let (eta, kappa, mu, zeta, eps) = (1.5f64, 5.0, 0.1, 0.1, 0.5);
    let f = |r: f64| {
        let g = kappa * (1.0 - 1.0 / r);
        r * r * ((1.0 - eta * eta + g).powi(2) + (2.0 * zeta * eta + mu * g).powi(2))
            - (eps * eta * eta).powi(2)
    };
    let mut roots = Vec::new();
    let grid: Vec<f64> = (0..=4000).map(|k| 1.0 + k as f64 * 1e-3).collect();
    for w in grid.windows(2) {
        let (mut a, mut b) = (w[0], w[1]);
        if f(a) * f(b) > 0.0 {
            continue;
        }
        for _ in 0..100 {
            let m = 0.5 * (a + b);
            if f(a) * f(m) <= 0.0 {
                b = m;
            } else {
                a = m;
            }
        }
        roots.push(0.5 * (a + b));
    }
    assert_eq!(roots.len(), 2, "{roots:?}");
    // each orbit's largest radius from its time series
    let csv = std::fs::read_to_string(out.join("orbits.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|c| *c == n).unwrap();
    let (ko, ky, kz) = (col("orbit"), col("disc.y"), col("disc.z"));
    let mut radius = [0.0f64; 3];
    for l in lines {
        let v: Vec<&str> = l.split(',').collect();
        let (y, z): (f64, f64) = (v[ky].parse().unwrap(), v[kz].parse().unwrap());
        let k: usize = v[ko].parse().unwrap();
        radius[k] = radius[k].max(y.hypot(z) / 1e-4);
    }
    let free = eps * eta * eta / ((1.0 - eta * eta).powi(2) + (2.0 * zeta * eta).powi(2)).sqrt();
    for (o, r) in orbits.iter().zip(radius) {
        let root = match (r < 1.0, o["stability"] == "stable") {
            (true, _) => free,
            (false, true) => roots[1],
            (false, false) => roots[0],
        };
        assert!(
            (r - root).abs() <= 1e-6 * root,
            "{} orbit R = {r} vs the closed form {root}",
            o["stability"]
        );
        assert_eq!(o["parameter"].as_f64(), Some(300.0));
    }
    let kinds: Vec<&str> = orbits
        .iter()
        .map(|o| o["stability"].as_str().unwrap())
        .collect();
    assert!(
        kinds.contains(&"stable") && kinds.contains(&"unstable"),
        "{kinds:?}"
    );
    let svg = std::fs::read_to_string(out.join("branch.svg")).unwrap();
    assert!(
        svg.contains("(transient sweep)"),
        "no overlay in the figure"
    );
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(page.contains("Orbits written"));
    // not a store: exit 2 naming the option
    let line = whirl([
        "branch",
        &model,
        "--param",
        "speed.rad_s=60:600",
        "--overlay",
        &model,
        "--out",
        &out.display().to_string(),
    ])
    .expect_bad_input()
    .to_string();
    assert!(
        line.contains("--overlay") && line.contains("not a whirl sweep store"),
        "{line}"
    );
}
