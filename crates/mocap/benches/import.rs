//! Import with fitting of a CMU walk (02_01, 343 frames at 120 Hz): time per whole file, from
//! which frames per second follow. Skipped when the shared data is absent.
#![allow(missing_docs)] // criterion_group! defines an undocumented public function.
use criterion::{criterion_group, criterion_main, Criterion};

fn import_walk(c: &mut Criterion) {
    let path = testdata::shared_data_dir().join("mocap/cmu-asfamc/02/02_01.amc");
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
