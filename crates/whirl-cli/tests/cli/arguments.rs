//! Bad command-line arguments: speed grids, speeds, node numbers, mode
//! counts and missing model files give exit 2 and one `error: ` line naming
//! the argument (or the file), without writing any output.

use crate::common::{two_disk, whirl, Run, TempDir};

/// Run `whirl SUB EXAMPLE ARGS…` on the two-disk example.
fn on_example(sub: &str, args: &[&str]) -> Run {
    let model = two_disk().display().to_string();
    let mut all = vec![sub.to_string(), model];
    all.extend(args.iter().map(|s| s.to_string()));
    whirl(&all)
}

/// Exit 2, one line containing every one of `needles`.
fn assert_bad(run: &Run, needles: &[&str]) {
    let line = run.expect_bad_input();
    for n in needles {
        assert!(
            line.contains(n),
            "`{}`: error line lacks `{n}`:\n{line}",
            run.cmdline
        );
    }
}

#[test]
fn campbell_decreasing_speed_grid() {
    let out = TempDir::new("args");
    let o = out.path().display().to_string();
    let run = on_example("campbell", &["--speeds-rpm", "10:5:3", "--out", &o]);
    assert_bad(&run, &["--speeds-rpm", "10:5:3"]);
    assert!(!out.path().exists(), "output dir created on bad arguments");
}

#[test]
fn campbell_speed_grid_not_a_number() {
    let out = TempDir::new("args");
    let o = out.path().display().to_string();
    let run = on_example("campbell", &["--speeds-rpm", "abc", "--out", &o]);
    assert_bad(&run, &["--speeds-rpm", "abc"]);
    assert!(!out.path().exists(), "output dir created on bad arguments");
}

#[test]
fn speed_grid_malformed_variants() {
    let out = TempDir::new("args");
    let o = out.path().display().to_string();
    for grid in [
        "0:8000:1",
        "0:8000",
        "0:1e400:3",
        "0:8000:x",
        "0:nan:3",
        "5:5:3",
    ] {
        for sub in ["campbell", "unbalance"] {
            let run = on_example(sub, &["--speeds-rpm", grid, "--out", &o]);
            assert_bad(&run, &["--speeds-rpm", grid]);
        }
    }
    assert!(!out.path().exists(), "output dir created on bad arguments");
}

#[test]
fn modal_speed_not_finite() {
    for v in ["nan", "inf"] {
        let run = on_example("modal", &["--speed-rpm", v]);
        assert_bad(&run, &["--speed-rpm"]);
    }
}

#[test]
fn modal_and_campbell_zero_modes() {
    assert_bad(&on_example("modal", &["--modes", "0"]), &["--modes"]);
    let out = TempDir::new("args");
    let o = out.path().display().to_string();
    assert_bad(
        &on_example(
            "campbell",
            &["--speeds-rpm", "0:1000:3", "--modes", "0", "--out", &o],
        ),
        &["--modes"],
    );
    assert_bad(
        &on_example(
            "campbell",
            &["--speeds-rpm", "0:1000:3", "--order", "0", "--out", &o],
        ),
        &["--order"],
    );
    assert!(!out.path().exists(), "output dir created on bad arguments");
}

#[test]
fn missing_model_file_names_the_path() {
    let dir = TempDir::new("missing-model");
    let missing = dir.join("no_such_model.toml");
    let m = missing.display().to_string();
    let out = dir.join("out").display().to_string();
    let cases: [Vec<&str>; 4] = [
        vec!["check", &m],
        vec!["modal", &m],
        vec!["campbell", &m, "--speeds-rpm", "0:1000:3", "--out", &out],
        vec!["unbalance", &m, "--speeds-rpm", "300:1000:3", "--out", &out],
    ];
    for args in cases {
        let run = whirl(&args);
        let line = run.expect_bad_input();
        assert!(
            line.starts_with(&format!("error: {m}: ")),
            "`{}`: error does not name the path first:\n{line}",
            run.cmdline
        );
    }
    assert!(!dir.path().exists(), "output written for a missing model");
}

#[test]
fn unbalance_node_out_of_range() {
    let out = TempDir::new("args");
    let o = out.path().display().to_string();
    for node in ["99", "0", "26"] {
        let run = on_example(
            "unbalance",
            &["--speeds-rpm", "300:1000:3", "--node", node, "--out", &o],
        );
        assert_bad(&run, &["--node", node, "1..=25"]);
    }
    let run = on_example(
        "unbalance",
        &["--speeds-rpm", "300:1000:3", "--node", "abc", "--out", &o],
    );
    assert_bad(&run, &["--node abc"]);
    let run = on_example(
        "unbalance",
        &[
            "--speeds-rpm",
            "300:1000:3",
            "--node",
            "casing:3",
            "--out",
            &o,
        ],
    );
    assert_bad(&run, &["--node casing:3", "rotor"]);
    assert!(!out.path().exists(), "output dir created on bad arguments");
}

#[test]
fn usage_errors_exit_2() {
    // clap's own usage errors (several lines, with a usage hint) still use exit 2.
    for args in [
        vec!["frobnicate"],
        vec!["modal"],
        vec!["campbell", "x.toml"],
        vec!["check", "x.toml", "--bogus"],
    ] {
        let run = whirl(&args);
        run.expect_code(2);
        assert!(
            run.stderr.starts_with("error: "),
            "`{}`:\n{}",
            run.cmdline,
            run.stderr
        );
        assert!(
            !run.stderr.contains("panicked"),
            "`{}`:\n{}",
            run.cmdline,
            run.stderr
        );
    }
}
