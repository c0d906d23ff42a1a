//! `whirl sensitivity`: the files, the closed form of a mass on springs,
//! and bad fields (exit 2, one line naming the file, the field and why).

use crate::common::{read_json, whirl, TempDir};

/// A body of mass m on springs: f = √(k/m)/2π, so the normalised
/// sensitivities are ½ to its own stiffness and −½ to the mass (1e-9: the
/// matrices' differences are exact for fields they are linear in), in
/// sensitivity.csv and summary.json.
#[test]
fn a_mass_on_springs_writes_its_closed_form() {
    let dir = TempDir::new("sens_model");
    std::fs::create_dir_all(dir.path()).unwrap();
    let model = dir.join("body.toml");
    std::fs::write(
        &model,
        "[[body]]\nname = \"disc\"\nmass = 2.0\nky = 8.0e4\nkz = 3.0e4\n\n[speed]\nrad_s = 0.0\n",
    )
    .unwrap();
    let out = TempDir::new("sens");
    let o = out.path().display().to_string();
    let m = model.display().to_string();
    whirl([
        "sensitivity",
        &m,
        "--param",
        "body[0].kz,body[0].mass",
        "--modes",
        "1",
        "--out",
        &o,
    ])
    .expect_ok();
    let csv = std::fs::read_to_string(out.join("sensitivity.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 2, "{csv}");
    for (row, want) in rows.iter().zip([0.5, -0.5]) {
        let v: f64 = row[5].parse().unwrap();
        assert!((v - want).abs() <= 1e-9, "{row:?}");
    }
    let s = read_json(&out.join("summary.json"));
    let f = s["sensitivity"]["frequency_hz"][0].as_f64().unwrap();
    let exact = (3.0e4f64 / 2.0).sqrt() / std::f64::consts::TAU;
    assert!((f - exact).abs() <= 1e-9 * exact, "{f} vs {exact}");
}

/// A field the model does not have, or one that is not a number: exit 2,
/// one line with the file, the field and the reason.
#[test]
fn a_bad_field_is_one_clear_line() {
    for field in ["bearing[7].kyy", "meta.name"] {
        let run = whirl([
            "sensitivity",
            "examples/two_disk_rotor.toml",
            "--param",
            field,
        ]);
        run.expect_code(2);
        let line = run.stderr.trim_end();
        assert!(!line.contains('\n'), "{line}");
        assert!(
            line.starts_with("error: examples/two_disk_rotor.toml: field `")
                && line.contains(field)
                && line.contains("not a numeric field"),
            "{line}"
        );
    }
}

/// `--criticals-rpm`: the two-disk rotor's four critical speeds below
/// 8000 rpm (paper 001's 1680 and 6450 rpm forward among them), the closed
/// form and `--fd` agreeing to 1e-6 of each row's largest normalised
/// sensitivity (the library test's bound); a grid with no crossing is bad
/// input (exit 2, one line).
#[test]
fn critical_speeds_by_both_methods_agree() {
    let rows = |fd: bool| {
        let out = TempDir::new("sens_crit");
        let o = out.path().display().to_string();
        let mut args = vec![
            "sensitivity",
            "examples/two_disk_rotor.toml",
            "--param",
            "disk[1].polar_inertia,rotor[0].section[1].outer_diameter",
            "--criticals-rpm",
            "0:8000:81",
            "--out",
            &o,
        ];
        if fd {
            args.push("--fd");
        }
        whirl(args).expect_ok();
        let s = read_json(&out.join("summary.json"));
        let speeds: Vec<f64> = s["sensitivity"]["speed_rpm"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let n: Vec<Vec<f64>> = s["sensitivity"]["normalised"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| {
                r.as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect()
            })
            .collect();
        (speeds, n)
    };
    let ((sa, na), (sb, nb)) = (rows(false), rows(true));
    assert_eq!(sa, sb);
    assert_eq!(sa.len(), 4, "{sa:?}");
    assert!(sa.iter().any(|s| (s - 1680.0).abs() < 5.0), "{sa:?}");
    for (ra, rb) in na.iter().zip(&nb) {
        let top = ra.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (a, b) in ra.iter().zip(rb) {
            assert!((a - b).abs() <= 1e-6 * top, "{ra:?} vs {rb:?}");
        }
    }
    let run = whirl([
        "sensitivity",
        "examples/two_disk_rotor.toml",
        "--param",
        "disk[1].mass",
        "--criticals-rpm",
        "0:500:11",
    ]);
    run.expect_code(2);
    assert!(
        run.stderr.trim_end() == "error: argument `--criticals-rpm`: no critical speed of order 1 between 0 and 500 rpm",
        "{}",
        run.stderr
    );
}
