//! `example-data`: regenerates the synthetic creep dataset.

/// Writes the synthetic creep dataset into `examples/`.
pub fn example_data() -> bool {
    use thermofrac_analysis::synthetic::{EXAMPLE, creep_example};
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/creep-synthetic.csv");
    match thermofrac_analysis::files::write_whole(&path, creep_example(&EXAMPLE)) {
        Ok(()) => {
            println!("wrote {}", path.display());
            true
        }
        Err(e) => {
            eprintln!("error: cannot write {}: {e}", path.display());
            false
        }
    }
}
