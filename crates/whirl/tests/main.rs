//! Integration tests of the whirl library (one test binary keeps link time low).

mod alloc;
mod architecture;
mod ball_bearing;
mod common;
mod contact;
mod conventions;
mod drive;
mod elements;
mod hb;
mod hb_ns;
mod hb_paper001;
mod hb_transient;
mod input_errors;
mod jeffcott;
mod lumped;
mod modal_fast_path;
mod newton_line_search;
mod partial_eigen;
mod sensitivity;
mod stepping;
mod timoshenko;
mod transient;
mod two_disk;
