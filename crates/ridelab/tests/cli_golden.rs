//! Golden values through the binary: a change in results fails loudly (issue 13, item 9).
//!
//! Every other determinism test compares the code with itself (1 vs 2 threads, resume vs
//! uninterrupted); this one compares it with bytes recorded once. It covers the whole
//! chain the engine owns: seed expansion and ChaCha8 stream, sampling, SBX and polynomial
//! mutation (`libm::pow`), non-dominated sorting, crowding, tournaments, ZDT1 and the CSV
//! writer's float formatting.
//!
//! **Regenerating deliberately** (after a change that is meant to change results, e.g. an
//! operator fix — say so in the commit message):
//!
//! ```text
//! cargo run -p ridelab -- tune --problem zdt1 --pop 20 --gen 10 --seed 1 --quiet --out /tmp/golden
//! sha256sum /tmp/golden/pareto.csv; wc -l /tmp/golden/pareto.csv
//! cargo test -p ridelab --test cli_golden -- --nocapture   # prints the FNV-1a value
//! ```
//!
//! and paste the printed values below. The hash is FNV-1a, 64 bits (offset basis
//! 0xcbf29ce484222325, prime 0x100000001b3, over the file's bytes), so no dependency is
//! needed; the SHA-256 is given for checking by hand with coreutils.

use std::process::Command;

/// `pareto.csv` of `tune --problem zdt1 --pop 20 --gen 10 --seed 1`: recorded with
/// rand_chacha 0.10.0, libm 0.2.16, after SBX/PM moved to `libm::pow`; regenerated when
/// the file gained its `id`, `compromise` and `knee` columns (the columns in between are
/// byte for byte those recorded before: FNV-1a 0x641ea4f13f87e595 without the new ones).
/// SHA-256 0632d8cbc5e9d77f477d180e9faed7e7530b108ce24b8f5f91c220c93749999c.
const ZDT1_PARETO_FNV1A: u64 = 0x88b4c29b5ff3799b;
/// Its number of lines (header + 12 members).
const ZDT1_PARETO_LINES: usize = 13;

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x100000001b3)
    })
}

#[test]
fn fnv1a_reference_values() {
    // the published test vectors of FNV-1a 64
    assert_eq!(fnv1a(b""), 0xcbf29ce484222325);
    assert_eq!(fnv1a(b"a"), 0xaf63dc4c8601ec8c);
    assert_eq!(fnv1a(b"foobar"), 0x85944171f73967e8);
}

#[test]
fn zdt1_pareto_csv_is_the_recorded_one() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("zdt1");
    for threads in ["1", "2"] {
        let o = Command::new(env!("CARGO_BIN_EXE_ridelab"))
            .args(["tune", "--problem", "zdt1", "--pop", "20", "--gen", "10"])
            .args(["--seed", "1", "--quiet", "--threads", threads, "--out"])
            .arg(&out)
            .output()
            .expect("the binary runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let csv = std::fs::read(out.join("pareto.csv")).unwrap();
        let (hash, lines) = (fnv1a(&csv), csv.iter().filter(|&&b| b == b'\n').count());
        println!("threads {threads}: FNV-1a {hash:#018x}, {lines} lines");
        assert_eq!(
            (hash, lines),
            (ZDT1_PARETO_FNV1A, ZDT1_PARETO_LINES),
            "ZDT1's pareto.csv changed (threads {threads}); if meant, regenerate (module docs):\n{}",
            String::from_utf8_lossy(&csv)
        );
    }
}
