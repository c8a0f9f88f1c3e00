//! Import with fitting of a CMU walk (02_01, 343 frames at 120 Hz): time per whole file, from
//! which frames per second follow. Skipped when the shared data is absent.
use criterion::{criterion_group, criterion_main, Criterion};
use std::path::{Path, PathBuf};

fn data_dir() -> PathBuf {
    std::env::var_os("DYNATRACK_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"))
}

fn import_walk(c: &mut Criterion) {
    let path = data_dir().join("mocap/cmu-asfamc/02/02_01.amc");
    if !path.exists() {
        eprintln!("SKIPPED: {} not found (set DYNATRACK_DATA)", path.display());
        return;
    }
    let mut group = c.benchmark_group("import");
    group.sample_size(10);
    group.bench_function("cmu_02_01_343_frames", |b| {
        b.iter(|| mocap::import(&path, &mocap::ImportOptions::default(), |_, _| {}).unwrap())
    });
    group.finish();
}

criterion_group!(benches, import_walk);
criterion_main!(benches);
