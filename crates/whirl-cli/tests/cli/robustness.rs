//! Behaviour outside the happy path that is not a bad-input error: a closed
//! stdout (`whirl … | head`) and agreement of the fast and the dense
//! (reference) eigen-solvers behind `whirl modal` / `--dense`.

use crate::common::{example, num, parse_json, two_disk, whirl};
use serde_json::Value;
use std::process::{Command, Stdio};

/// `whirl modal … --json | head -c0`: the reader is gone before whirl
/// writes. Expected: whirl stops quietly. KNOWN FAILURE at the time of
/// writing: `println!` panics with "failed printing to stdout: Broken pipe".
#[test]
fn closed_stdout_does_not_panic() {
    let model = two_disk();
    for args in [
        vec!["modal", "--json"],
        vec!["check", "--json"],
        vec!["check"],
    ] {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_whirl"));
        cmd.arg(args[0]).arg(&model).args(&args[1..]);
        let mut child = cmd
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .env_remove("RUST_BACKTRACE")
            .spawn()
            .expect("spawn whirl");
        // Close the read end at once: the model is parsed and solved before
        // anything is printed, so the first write meets a closed pipe.
        drop(child.stdout.take());
        let out = child.wait_with_output().expect("wait for whirl");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !stderr.contains("panicked"),
            "`whirl {}` with stdout closed panicked:\n{stderr}",
            args.join(" ")
        );
    }
}

/// Modes from `whirl modal … --json [--dense]`.
fn modes(speed: &str, n: &str, dense: bool) -> Vec<Value> {
    let model = two_disk().display().to_string();
    let mut args = vec![
        "modal",
        &model,
        "--speed-rpm",
        speed,
        "--modes",
        n,
        "--json",
    ];
    if dense {
        args.push("--dense");
    }
    let run = whirl(&args);
    run.expect_ok();
    parse_json(&run)["modes"]
        .as_array()
        .cloned()
        .unwrap_or_default()
}

fn assert_fast_matches_dense(speed: &str, n: &str) {
    let (fast, dense) = (modes(speed, n, false), modes(speed, n, true));
    let f = |m: &[Value]| -> Vec<String> {
        m.iter()
            .map(|x| {
                format!(
                    "{:.4}/{:.4}",
                    num(x, "natural_frequency_hz"),
                    num(x, "damped_frequency_hz")
                )
            })
            .collect()
    };
    let msg = || {
        format!(
            "--speed-rpm {speed} --modes {n}: fast {:?}\n dense {:?}",
            f(&fast),
            f(&dense)
        )
    };
    assert_eq!(
        fast.len(),
        dense.len(),
        "fast and dense solvers return different mode counts\n{}",
        msg()
    );
    for (a, b) in fast.iter().zip(&dense) {
        let (fa, fb) = (
            num(a, "natural_frequency_hz"),
            num(b, "natural_frequency_hz"),
        );
        assert!(
            (fa - fb).abs() <= 1e-5 * fb,
            "natural frequencies differ ({fa} vs {fb})\n{}",
            msg()
        );
        let (da, db) = (num(a, "damped_frequency_hz"), num(b, "damped_frequency_hz"));
        assert!(
            (da - db).abs() <= 1e-5 * fb,
            "damped frequencies differ ({da} vs {db})\n{}",
            msg()
        );
    }
}

#[test]
fn fast_and_dense_solvers_agree_on_the_default_modes() {
    for speed in ["0", "3000", "8000"] {
        assert_fast_matches_dense(speed, "8");
    }
}

/// Regression: above the underdamped modes the two solvers used to disagree
/// on which (nearly) overdamped eigenvalues count as modes (at 0 rpm with
/// `--modes 1000` the fast path added three with f_d = 0, ζ = 1; at 3000 rpm
/// with `--modes 30` the dense path returned dozens of f_d ≈ 0.005 Hz
/// "modes" near 1694 Hz). Both now report only modes with ζ < 0.999.
/// "All modes" is `--modes 100`, the model's DOF count: more is refused
/// (issue 21), see below.
#[test]
fn fast_and_dense_solvers_agree_on_all_modes() {
    assert_fast_matches_dense("0", "100");
    assert_fast_matches_dense("3000", "30");
}

/// Issue 21: asking for more modes than the model has DOFs is bad input
/// with one line naming the argument and the DOF count (it used to return
/// what there was), for `modal` and `campbell`; a model with fewer DOFs
/// than the default 8 gets all of its modes without an error.
#[test]
fn more_modes_than_dofs_is_refused() {
    let m = two_disk();
    let line = whirl([
        "modal".as_ref(),
        m.as_os_str(),
        "--modes".as_ref(),
        "1000".as_ref(),
    ])
    .expect_bad_input()
    .to_string();
    assert!(
        line.contains("modes") && line.contains("100 DOFs"),
        "{line}"
    );
    let out = std::env::temp_dir().join(format!("whirl_modes_{}", std::process::id()));
    let line = whirl([
        "campbell".as_ref(),
        m.as_os_str(),
        "--modes".as_ref(),
        "101".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ])
    .expect_bad_input()
    .to_string();
    assert!(line.contains("at most 100 modes"), "{line}");
    let small = example("rotor_casing_nes/base.toml");
    whirl(["modal".as_ref(), small.as_os_str()]).expect_ok();
}
