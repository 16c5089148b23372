//! The checked-in header is what cbindgen generates from the crate now: a change of the C
//! interface without the header (or the reverse) fails here. `RIDELAB_BLESS=1 cargo test
//! -p ridelab-ffi --test header` rewrites the header.

use std::path::Path;

#[test]
fn the_header_is_generated_from_the_crate() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).unwrap();
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen reads the crate")
        .write(&mut generated);
    let generated = String::from_utf8(generated).unwrap();
    let path = crate_dir.join("include/ridelab_controller.h");
    if std::env::var_os("RIDELAB_BLESS").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        checked_in == generated,
        "{} differs from what cbindgen generates from the crate; run \
         `RIDELAB_BLESS=1 cargo test -p ridelab-ffi --test header` and commit the header",
        path.display()
    );
}
