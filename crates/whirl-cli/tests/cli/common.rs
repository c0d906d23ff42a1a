//! Shared helpers: running the binary, locating fixtures and examples,
//! self-cleaning temporary directories, and assertions on error output.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Result of one run of the binary.
pub struct Run {
    /// Exit code (`None` if killed by a signal).
    pub code: Option<i32>,
    /// Standard output, lossily decoded.
    pub stdout: String,
    /// Standard error, lossily decoded.
    pub stderr: String,
    /// The command line, for failure messages.
    pub cmdline: String,
}

/// Run `whirl ARGS…` from the workspace root and capture everything.
pub fn whirl<I, S>(args: I) -> Run
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    whirl_env(args, &[])
}

/// [`whirl`] with extra environment variables.
pub fn whirl_env<I, S>(args: I, env: &[(&str, &std::ffi::OsStr)]) -> Run
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let args: Vec<std::ffi::OsString> = args
        .into_iter()
        .map(|a| a.as_ref().to_os_string())
        .collect();
    let cmdline = format!(
        "whirl {}",
        args.iter()
            .map(|a| a.to_string_lossy().into_owned())
            .collect::<Vec<_>>()
            .join(" ")
    );
    let out = Command::new(env!("CARGO_BIN_EXE_whirl"))
        .args(&args)
        .current_dir(workspace_root())
        .env_remove("RUST_BACKTRACE")
        .envs(env.iter().copied())
        .output()
        .unwrap_or_else(|e| panic!("cannot run `{cmdline}`: {e}"));
    Run {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        cmdline,
    }
}

impl Run {
    /// Panic with the full output unless the exit code is `code`.
    pub fn expect_code(&self, code: i32) -> &Self {
        assert_eq!(
            self.code,
            Some(code),
            "`{}`: expected exit code {code}\n--- stdout:\n{}\n--- stderr:\n{}",
            self.cmdline,
            self.stdout,
            self.stderr
        );
        self
    }

    /// The single error line on stderr; panics unless stderr is exactly one
    /// non-empty line starting with `error: ` and nothing panicked.
    pub fn error_line(&self) -> &str {
        let ctx = || format!("`{}`\n--- stderr:\n{}", self.cmdline, self.stderr);
        assert!(
            !self.stderr.contains("panicked"),
            "the binary panicked: {}",
            ctx()
        );
        let body = self.stderr.strip_suffix('\n').unwrap_or(&self.stderr);
        assert!(
            !body.contains('\n') && !body.contains('\r'),
            "stderr is not one line: {}",
            ctx()
        );
        assert!(!body.trim().is_empty(), "stderr is empty: {}", ctx());
        assert!(
            body.starts_with("error: "),
            "stderr does not start with `error: `: {}",
            ctx()
        );
        assert!(
            body.len() > "error: ".len() + 3,
            "error line says nothing: {}",
            ctx()
        );
        body
    }

    /// Exit 2 with one error line and nothing on stdout; returns the line.
    pub fn expect_bad_input(&self) -> &str {
        self.expect_code(2);
        assert!(
            self.stdout.trim().is_empty(),
            "`{}`: stdout not empty on bad input:\n{}",
            self.cmdline,
            self.stdout
        );
        self.error_line()
    }

    /// Exit 0 and no panic; returns stdout.
    pub fn expect_ok(&self) -> &str {
        self.expect_code(0);
        assert!(
            !self.stderr.contains("panicked"),
            "`{}` panicked:\n{}",
            self.cmdline,
            self.stderr
        );
        &self.stdout
    }
}

/// The workspace root (two levels above this crate).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `examples/NAME` of the workspace.
pub fn example(name: &str) -> PathBuf {
    let p = workspace_root().join("examples").join(name);
    assert!(p.is_file(), "example {} is missing", p.display());
    p
}

/// `examples/two_disk_rotor.toml` (paper 001, loading condition 1).
pub fn two_disk() -> PathBuf {
    example("two_disk_rotor.toml")
}

/// A fixture under this crate's `tests/` directory.
pub fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join(rel)
}

/// A unique directory under the system temp dir, removed on drop (also when
/// the test fails and unwinds). It is *not* created: commands with `--out`
/// create it themselves, and bad-input tests check that they do not.
pub struct TempDir(PathBuf);

impl TempDir {
    /// A fresh path tagged with `label`.
    pub fn new(label: &str) -> TempDir {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!(
            "whirl-cli-test-{label}-{}-{nanos}-{n}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        TempDir(dir)
    }

    /// The directory path.
    pub fn path(&self) -> &Path {
        &self.0
    }

    /// A file inside the directory.
    pub fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Read and parse a JSON file, with the path in the panic message.
pub fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("{} is not JSON: {e}\n{text}", path.display()))
}

/// Parse stdout as JSON.
pub fn parse_json(run: &Run) -> serde_json::Value {
    serde_json::from_str(&run.stdout)
        .unwrap_or_else(|e| panic!("`{}`: stdout is not JSON: {e}\n{}", run.cmdline, run.stdout))
}

/// `v[key]` as f64, panicking with context when absent or not a number.
pub fn num(v: &serde_json::Value, key: &str) -> f64 {
    v.get(key)
        .and_then(|x| x.as_f64())
        .unwrap_or_else(|| panic!("field `{key}` missing or not a number in {v}"))
}
