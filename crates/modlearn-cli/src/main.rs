//! `modlearn`: learn distributed controllers for modular robots (see the library, `src/lib.rs`).

fn main() {
    modlearn_cli::main()
}
