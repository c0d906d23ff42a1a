//! `--help` and `--version`: exit 0, and every subcommand's help ends with a
//! runnable example and names its options (the speed units); and the docs
//! cite no path outside the repository.

use crate::common::whirl;

const SUBCOMMANDS: [&str; 6] = [
    "check",
    "modal",
    "sensitivity",
    "campbell",
    "unbalance",
    "branch",
];

#[test]
fn every_subcommand_help_has_an_example() {
    for sub in SUBCOMMANDS {
        let run = whirl([sub, "--help"]);
        let out = run.expect_ok();
        assert!(
            out.contains("Example:"),
            "`whirl {sub} --help` has no `Example:`:\n{out}"
        );
        assert!(
            out.contains(&format!("whirl {sub} ")),
            "`whirl {sub} --help` example does not run `whirl {sub}`:\n{out}"
        );
    }
}

#[test]
fn top_level_help_lists_the_subcommands() {
    let run = whirl(["--help"]);
    let out = run.expect_ok();
    for sub in SUBCOMMANDS {
        assert!(
            out.contains(sub),
            "`whirl --help` does not list `{sub}`:\n{out}"
        );
    }
}

#[test]
fn version() {
    let run = whirl(["--version"]);
    let out = run.expect_ok();
    assert!(out.starts_with("whirl "), "{out}");
}

/// Issue 22 item 17: the speed options in every unit are in `--help`.
#[test]
fn help_names_the_speed_units() {
    for (sub, flags) in [
        ("modal", ["--speed-rpm", "--speed-rad-s", "--speed-hz"]),
        (
            "sensitivity",
            ["--speed-rpm", "--speed-rad-s", "--speed-hz"],
        ),
        (
            "campbell",
            ["--speeds-rpm", "--speeds-rad-s", "--speeds-hz"],
        ),
        (
            "unbalance",
            ["--speeds-rpm", "--speeds-rad-s", "--speeds-hz"],
        ),
    ] {
        let run = whirl([sub, "--help"]);
        let out = run.expect_ok();
        for f in flags {
            assert!(out.contains(f), "`whirl {sub} --help` lacks {f}:\n{out}");
        }
    }
    let out = whirl(["simulate", "--help"]).expect_ok().to_string();
    assert!(out.contains("SIGTERM"), "{out}");
}

/// Issue 22 item 19: the docs, the examples' headers, the README, the
/// sources and the Python package cite the papers by their full reference
/// (docs/references.md), never by a path outside the repository (the
/// papers' folder beside a build's checkout, a build machine's absolute
/// path).
#[test]
fn no_path_points_outside_the_repository() {
    let root = crate::common::workspace_root();
    let mut files = vec![root.join("README.md")];
    fn walk(dir: &std::path::Path, files: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, files);
            } else if p.extension().is_some_and(|x| {
                ["md", "toml", "rs", "py", "pyi", "csv"].contains(&x.to_str().unwrap_or(""))
            }) {
                files.push(p);
            }
        }
    }
    for d in [
        "docs",
        "examples",
        "python",
        "crates/whirl/src",
        "crates/whirl-cli/src",
        "crates/whirl-io/src",
        "crates/whirl-plot/src",
        "crates/whirl-py/src",
    ] {
        walk(&root.join(d), &mut files);
    }
    let mut bad = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap_or_default();
        for (i, line) in text.lines().enumerate() {
            for needle in [
                "seeds/",
                "../shared",
                "/work/",
                "/tmp/pyenv",
                "/home/",
                "/Users/",
            ] {
                if line.contains(needle) {
                    bad.push(format!("{}:{}: {needle}: {line}", f.display(), i + 1));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "paths outside the repository:\n{}",
        bad.join("\n")
    );
    let refs = std::fs::read_to_string(root.join("docs/references.md")).unwrap();
    for n in 0..5 {
        assert!(refs.contains(&format!("id=\"paper-00{n}\"")), "paper 00{n}");
    }
}
