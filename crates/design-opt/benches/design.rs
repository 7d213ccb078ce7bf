//! One NSGA-II generation (ask → evaluate → tell) of the design search with population 100 and
//! 10⁵ workspace samples per design, on one core and on two; ZDT1 generations; single design
//! evaluations of 2 and 8 modules. Seeded inputs; the state is cloned outside the timed region.

// A benchmark may abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use modex_design_opt::design_problem::{DesignProblem, DesignProblemConfig, ModuleDesign};
use modex_design_opt::evaluate_design;
use modex_design_opt::nsga2::{Nsga2, Nsga2Options, Problem, evaluate_all};
use modex_design_opt::zdt::{Zdt, ZdtKind};
use std::hint::black_box;

/// A state whose next `ask` is generation 1's offspring (the initial population is told).
fn after_initial<P: Problem>(problem: &P, population: usize) -> Nsga2 {
    let mut state = Nsga2::new(
        problem.variables().to_vec(),
        problem.senses().to_vec(),
        Nsga2Options {
            population,
            seed: 0,
            ..Nsga2Options::default()
        },
    )
    .unwrap();
    let objectives = evaluate_all(problem, state.ask()).unwrap();
    state.tell(objectives).unwrap();
    state
}

fn generation<P: Problem>(problem: &P, mut state: Nsga2) -> Nsga2 {
    let objectives = evaluate_all(problem, state.ask()).unwrap();
    state.tell(objectives).unwrap();
    state
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn bench(c: &mut Criterion) {
    let design = DesignProblem::new(DesignProblemConfig::default()).unwrap();
    let state = after_initial(&design, 100);
    let mut g = c.benchmark_group("nsga2_generation_design_pop100_1e5");
    g.sample_size(10);
    for threads in [1, 2] {
        let pool = pool(threads);
        g.bench_function(BenchmarkId::new("threads", threads), |b| {
            b.iter_batched(
                || state.clone(),
                |s| pool.install(|| black_box(generation(&design, s))),
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();

    let mut g = c.benchmark_group("design_evaluation_1e5");
    g.sample_size(10);
    let one = pool(1);
    for modules in [2, 8] {
        let d = ModuleDesign::spec_default(modules);
        g.bench_function(BenchmarkId::new("modules", modules), |b| {
            b.iter(|| one.install(|| black_box(evaluate_design(design.config(), &d, 7).unwrap())))
        });
    }
    g.finish();

    let zdt = Zdt::new(ZdtKind::Zdt1, 30).unwrap();
    let mut g = c.benchmark_group("nsga2_generation_zdt1_n30");
    for population in [100, 200] {
        let state = after_initial(&zdt, population);
        g.bench_function(BenchmarkId::new("population", population), |b| {
            b.iter_batched(
                || state.clone(),
                |s| one.install(|| black_box(generation(&zdt, s))),
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

/// One tuning evaluation's unit of work on one core: one E8 draw (7.5 s at h = 10⁻⁵, 750 000
/// plant steps) of law B with the printed gains, under eq. 78 on a ±10 % plant (target ≤ 1 s).
fn bench_tuning(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/tuning");
    let config = modex_design_opt::load_tuning_file(&root.join("e8-law-b.toml")).unwrap();
    let problem = modex_design_opt::TuningProblem::new(config).unwrap();
    let params = problem.config().controller.clone();
    let mut g = c.benchmark_group("tuning");
    g.sample_size(10);
    g.bench_function("e8_law_b_one_draw_7.5s_h1e-5", |b| {
        b.iter(|| black_box(problem.run_draw(&params, 0).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench, bench_tuning);
criterion_main!(benches);
