//! Discovery throughput (issue 8: 1e6 samples × 3 channels analysed in < 10 s): the planar
//! stage (3 PPCA commands, 3 probes) with a hidden effect, 1e6 samples at 1 kHz. The peer is
//! the nominal replay alone (one simulation of the record): the ratio says how many replays a
//! whole discovery costs.

use criterion::{criterion_group, criterion_main, Criterion};
use flexstage_core::discovery::eval::generate_len;
use flexstage_core::discovery::nominal::StageFiles;
use flexstage_core::discovery::select::{discover, Options};
use flexstage_core::discovery::simulate::simulate;
use flexstage_core::discovery::simulate::Signals;
use flexstage_core::timeseries::ChannelKind;

fn bench(c: &mut Criterion) {
    let files = StageFiles::embedded();
    let g = generate_len(&files, "planar_3dof", &["sensor_gain"], 5, 1_000_000).expect("generate");
    let sig = Signals {
        time: g.ts.time.clone(),
        dt_s: g.ts.time[1] - g.ts.time[0],
        cmd: g
            .ts
            .of_kind(ChannelKind::Command)
            .map(|c| c.values.clone())
            .collect(),
    };
    let mut grp = c.benchmark_group("discovery_1e6x3");
    grp.sample_size(10);
    grp.bench_function("nominal_replay", |b| {
        b.iter(|| simulate(&g.model, &[], &sig).expect("simulates"))
    });
    grp.bench_function("discover", |b| {
        b.iter(|| {
            let out =
                discover(&g.model, &g.ts, &Options::default(), &mut |_, _| {}).expect("discovers");
            assert_eq!(out.report.causes[0].id, "sensor_gain");
            out
        })
    });
    grp.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
