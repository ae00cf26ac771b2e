//! Benchmarks: the forward models (the unit of work), one inner solve, and
//! whole reconstructions of the seed's Table 1 with both models. Compare them
//! as ratios within one run: `cargo bench --bench precrash`.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use precrash::case::{self, ModelKind};
use precrash::estimation::{Settings, reconstruct};
use precrash::internals::model::{self, Model};
use precrash::internals::problem::State;
use precrash::internals::{inner, problem::Problem};

fn benches(c: &mut Criterion) {
    let fwd = case::read(Path::new("cases/forward-example.toml")).unwrap();
    let (collision, _) = precrash::forward::collision(&fwd).unwrap();
    let state = State {
        speeds: [20.0, 15.0],
        headings: [0.52, -2.6],
        azimuth: -0.32,
        elevation: -0.06,
        magnitude: 17_600.0,
        bodies: collision.bodies,
        normal: Some(collision.frame.normal_heading()),
        decelerations: [f64::NAN; 2],
        lines: [None; 2],
        angular_impulses: [[0.0; 2]; 2],
        road_friction: f64::NAN,
    };
    let frame = collision.frame;
    for (name, m) in [("rigid3d", Model::Rigid3d), ("ntb-ratio", Model::NtbSame)] {
        c.bench_function(&format!("forward {name} (forward-example)"), |b| {
            b.iter(|| model::evaluate(m, frame, black_box(&state)))
        });
    }

    let seed = case::read(Path::new("cases/seed-table1.toml")).unwrap();
    let problem = Problem::from_case(&seed).unwrap();
    let outer = vec![-0.29, -0.035, -0.033];
    let (y, s) = (problem.measured(), problem.sigmas());
    c.bench_function("inner solve (seed-table1, one outer point)", |b| {
        b.iter(|| {
            let (a, cst) = problem.inner_affine(black_box(&outer));
            inner::solve(&a, &cst, &y, &s, &problem.inner, &[], None, None)
        })
    });

    let settings = Settings::default();
    let probe = precrash::internals::outer::search(&problem, &settings);
    c.bench_function(
        "refine seed-table1 from the optimum (one Monte Carlo refit)",
        |b| {
            b.iter(|| {
                precrash::internals::outer::refine(black_box(&problem), &settings, &probe.outer)
            })
        },
    );
    for kind in [ModelKind::Rigid3d, ModelKind::NtbRatio] {
        let mut case = seed.clone();
        case.model = kind;
        c.bench_function(&format!("reconstruct seed-table1 {}", kind.name()), |b| {
            b.iter(|| reconstruct(black_box(&case), &settings).unwrap())
        });
    }
    // Evidence: the Gauss–Newton inner block (docs/inverse.md).
    for name in ["evidence-runout", "evidence-runout-edr", "evidence-ees"] {
        let case = case::read(Path::new(&format!("cases/{name}.toml"))).unwrap();
        c.bench_function(&format!("reconstruct {name}"), |b| {
            b.iter(|| reconstruct(black_box(&case), &settings).unwrap())
        });
    }
}

fn monte_carlo(c: &mut Criterion) {
    let seed = case::read(Path::new("cases/seed-table1.toml")).unwrap();
    let problem = Problem::from_case(&seed).unwrap();
    let settings = Settings::default();
    let point = precrash::internals::outer::search(&problem, &settings);
    let state = problem.state(&point.outer, point.inner.q.as_slice());
    let mut group = c.benchmark_group("monte carlo seed-table1, 1000 samples");
    group.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        group.bench_function(format!("{threads} thread(s)"), |b| {
            b.iter(|| {
                pool.install(|| {
                    precrash::internals::montecarlo::run(
                        &problem,
                        &settings,
                        &point.outer,
                        &state,
                        1000,
                        7,
                        &|| {},
                    )
                })
            })
        });
    }
    group.finish();
}

criterion_group!(group, benches, monte_carlo);
criterion_main!(group);
