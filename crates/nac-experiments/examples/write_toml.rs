//! Writes the built-in experiments as TOML into assets/experiments/.
fn main() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/experiments");
    std::fs::create_dir_all(&dir).unwrap();
    for name in nac_experiments::paper::BUILT_IN {
        let e = nac_experiments::paper::built_in(name).unwrap();
        std::fs::write(dir.join(format!("{name}.toml")), e.to_toml()).unwrap();
    }
    let e = nac_experiments::paper::bad_prior();
    std::fs::write(dir.join("bad-prior.toml"), e.to_toml()).unwrap();
}
