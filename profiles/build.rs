//! Embeds every shipped profile into the library so that `dualtile` finds its
//! profiles from any working directory, and so that adding a profile is only
//! adding a file.
use std::fmt::Write as _;
use std::path::Path;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut code = String::from(
        "/// Shipped profiles: (path shown in messages, TOML text).\npub(crate) static BUILTIN: &[(&str, &str)] = &[\n",
    );
    for dir in ["printers", "materials"] {
        let dir_path = root.join(dir);
        println!("cargo:rerun-if-changed={}", dir_path.display());
        let mut files: Vec<_> = std::fs::read_dir(&dir_path)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir_path.display()))
            .map(|entry| entry.expect("directory entry").path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        files.sort();
        for file in files {
            let name = file.file_name().unwrap().to_string_lossy().into_owned();
            println!("cargo:rerun-if-changed={}", file.display());
            writeln!(code, "    (\"profiles/{dir}/{name}\", include_str!({:?})),", file.display().to_string()).unwrap();
        }
    }
    code.push_str("];\n");
    let out = Path::new(&std::env::var("OUT_DIR").unwrap()).join("builtin.rs");
    std::fs::write(out, code).unwrap();
}
