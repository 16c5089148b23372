//! Tells the code whether it is compiled without optimisation (`cfg(unoptimized)`).
//!
//! The fitness-only loop's passes (`fitness.rs`) are `#[inline(always)]` into the
//! functions compiled for AVX-512 and AVX2, so that their vector operations are single
//! instructions. Without optimisation every inlined pass keeps all its temporaries in
//! stack slots of their own, and the eighteen passes of one kernel instance (three
//! reference/force variants × six widths) made a 2.2 MB frame — more than the 2 MiB of a
//! spawned thread (a `cargo test` thread included). Unoptimised, the passes are therefore
//! separate functions, each with its own frame; the optimised code is not affected (there
//! the vector operations are what must be inlined, and a frame is a few kilobytes).
fn main() {
    println!("cargo::rustc-check-cfg=cfg(unoptimized)");
    println!("cargo::rerun-if-env-changed=OPT_LEVEL");
    if std::env::var("OPT_LEVEL").as_deref() == Ok("0") {
        println!("cargo::rustc-cfg=unoptimized");
    }
}
