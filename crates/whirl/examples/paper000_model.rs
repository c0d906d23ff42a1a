//! Print the `[[body]]`, `[[dof]]` and `[[matrix]]` blocks of paper 000's
//! vertical rotor (the assumed-mode model derived in
//! `whirl::validation::paper000`) with the paper's support, 5000 N/m and
//! 10 N·s/m: the lumped part of `examples/vertical_rotor/rotor.toml`.
//!
//! `cargo run -p whirl --example paper000_model`

fn main() {
    print!(
        "{}",
        whirl::validation::paper000::PAPER000.model_blocks(5000.0, 10.0)
    );
}
