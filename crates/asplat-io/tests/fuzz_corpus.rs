//! Replays every file of the fuzzers' corpora (`fuzz/corpus/<target>/`)
//! through the reader its target fuzzes, on stable Rust, so what the
//! fuzzers found stays fixed: each input gives `Ok` or a clean one-line
//! error naming the file, never a panic. The seeds (written by
//! `cargo run -p asplat-io --example fuzz_seeds -- fuzz/corpus`, but for
//! two version-1 compact files kept from before) must read.
use asplat_io::{read_bytes, Loaded};
use std::path::{Path, PathBuf};

/// The name a target's inputs are read under (as its fuzz target does).
fn name_for(target: &str) -> String {
    match target {
        "splats" => "fuzz.ply".into(),
        "compact" => "fuzz.asz".into(),
        t => format!("fuzz.{t}"),
    }
}

/// How many points (or splats) each seed holds, by its file name.
fn seed_count(target: &str, file: &str) -> Option<usize> {
    let seeds: &[(&str, &str, usize)] = &[
        ("ply", "ascii.ply", 30),
        ("ply", "le.ply", 30),
        ("ply", "be.ply", 30),
        ("obj", "patch.obj", 30),
        ("xyz", "patch.xyz", 30),
        ("ifs", "patch.ifs", 30),
        ("pcd", "ascii.pcd", 30),
        ("pcd", "binary.pcd", 30),
        ("pcd", "binary_compressed.pcd", 30),
        ("las", "v12_f0.las", 30),
        ("las", "v12_f3.las", 30),
        ("las", "v14_f7.las", 30),
        ("las", "v12_f3.laz", 30),
        ("e57", "cartesian.e57", 30),
        ("e57", "spherical.e57", 30),
        ("zip", "ply.zip", 30),
        ("zip", "obj.zip", 30),
        ("splats", "quadrics.ply", 5),
        ("splats", "clipped.ply", 5),
        ("compact", "quadrics.asz", 5),
        ("compact", "quadrics-zstd.asz", 5),
        ("compact", "clipped.asz", 5),
        ("compact", "quadrics-v3.asz", 5),
        ("compact", "clipped-v3.asz", 5),
        // written by the example at layout version 1, before the clip
        // lines, and kept: the reader's version-1 path stays replayed
        ("compact", "quadrics-v1.asz", 5),
        ("compact", "quadrics-zstd-v1.asz", 5),
    ];
    seeds
        .iter()
        .find(|(t, f, _)| *t == target && *f == file)
        .map(|s| s.2)
}

fn corpus_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus")
}

#[test]
fn every_corpus_file_reads_or_fails_cleanly() {
    let root = corpus_root();
    let mut targets: Vec<_> = std::fs::read_dir(&root)
        .expect("fuzz/corpus is committed")
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    targets.sort();
    assert!(targets.len() >= 11, "a corpus per reader: {targets:?}");
    let (mut files, mut seeds) = (0, 0);
    for dir in targets {
        let target = dir.file_name().unwrap().to_string_lossy().into_owned();
        let name = name_for(&target);
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let bytes = std::fs::read(&path).unwrap();
            let file = path.file_name().unwrap().to_string_lossy().into_owned();
            let got = std::panic::catch_unwind(|| read_bytes(&name, &bytes))
                .unwrap_or_else(|_| panic!("{target}/{file} panicked the reader"));
            files += 1;
            match (&got, seed_count(&target, &file)) {
                (Ok(loaded), Some(n)) => {
                    let count = match loaded {
                        Loaded::Points(c) => c.len(),
                        Loaded::Splats(s) => s.splats.len(),
                    };
                    assert_eq!(count, n, "seed {target}/{file}");
                    // the clipped seeds keep their two clip lines
                    if let (true, Loaded::Splats(s)) = (file.starts_with("clipped."), loaded) {
                        assert_eq!(s.clipped(), 2, "seed {target}/{file}");
                    }
                    seeds += 1;
                }
                (Err(e), Some(_)) => panic!("seed {target}/{file} must read: {e}"),
                (Err(e), None) => {
                    let msg = e.to_string();
                    assert!(
                        // a zip's entry is named inside it: `fuzz.zip/a.ply: …`
                        (msg.starts_with(&format!("{name}: "))
                            || msg.starts_with(&format!("{name}/")))
                            && !msg.contains('\n'),
                        "{target}/{file}: not a one-line error naming the file: {msg:?}"
                    );
                }
                (Ok(_), None) => {}
            }
        }
    }
    assert_eq!(seeds, 26, "every seed is in the corpus");
    eprintln!("replayed {files} corpus files ({seeds} seeds)");
}

#[test]
fn the_conf_seed_parses() {
    let p = corpus_root().join("conf/scans.conf");
    let text = std::fs::read_to_string(&p).expect("the .conf seed");
    let scans = asplat_io::conf::parse_conf(&text, &p).unwrap();
    assert_eq!(scans.len(), 2);
}
