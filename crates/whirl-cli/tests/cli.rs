//! Integration tests of the `whirl` binary: run it as a child process the
//! way a user would and check exit codes, error messages and output files.
//!
//! - [`bad_input`]: malformed/inconsistent model files (fixtures in
//!   `tests/bad_input/`) must give exit 2 and one precise error line from
//!   each command they are run against (check, modal, campbell, simulate).
//!
//! Separate targets: `tests/fuzz.rs` (the seeded mutation fuzzer of the
//! examples) and `tests/memory.rs` (peak-memory budgets; own allocator).
//! - [`arguments`]: bad command-line arguments give exit 2 and one line.
//! - [`contract`]: JSON/CSV/PNG outputs and their field names, plus the
//!   reference numbers of the paper-001 two-disk rotor.
//! - [`help`]: every subcommand's `--help`.
//! - [`robustness`]: closed stdout, fast vs dense eigen-solver, the `--out`
//!   directory (a second run removes the first run's files; a file as `--out`).
//! - [`report`]: `--report` (HTML run report), including the headless
//!   Chromium check.
//! - [`sensitivity`]: `whirl sensitivity` (files, the closed form of a
//!   mass on springs, bad fields).
//! - [`simulate`]: transient runs (outputs, divergence, Ctrl-C, SIGTERM and
//!   SIGHUP, setup errors) and `whirl validate`.
//! - [`sweep`]: `whirl sweep` / `whirl merge` (determinism, shards, resume
//!   after SIGKILL and after SIGTERM, count limits, the Jeffcott rub branches).
//!
//! The crate root of a test target resolves `mod x;` next to itself, hence
//! the `#[path]` attributes pointing into `tests/cli/`.

#[path = "cli/arguments.rs"]
mod arguments;
#[path = "cli/bad_input.rs"]
mod bad_input;
#[path = "cli/branch.rs"]
mod branch;
#[path = "cli/common.rs"]
mod common;
#[path = "cli/contract.rs"]
mod contract;
#[path = "cli/help.rs"]
mod help;
#[path = "cli/report.rs"]
mod report;
#[path = "cli/robustness.rs"]
mod robustness;
#[path = "cli/sensitivity.rs"]
mod sensitivity;
#[path = "cli/simulate.rs"]
mod simulate;
#[path = "cli/sweep.rs"]
mod sweep;
