//! The per-generation and per-sample hot paths allocate nothing once their workspaces exist
//! (a counting global allocator, in its own test binary).

use modex_design_opt::closed_form::{DesignParameters, closed_form_alternatives};
use modex_design_opt::design_problem::{
    ManipulabilityWorkspace, ModuleDesign, mean_manipulability,
};
use modex_design_opt::pareto::{ParetoWorkspace, hypervolume_2d};
use modex_design_opt::utility::{aggregate_utility, torque_utility, workspace_utility};
use modex_design_opt::{Torque, Volume};
use modex_kinematics::Model;
use modex_lie::testing::{CountingAllocator, count_allocations as count};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn design_hot_paths_do_not_allocate() {
    assert!(count(|| drop(std::hint::black_box(vec![1u8; 16]))) > 0);

    // Ranking a (μ + λ) population of 200 with 4 objectives, after a first sort sized the
    // workspace.
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let objectives: Vec<f64> = (0..200 * 4).map(|_| rng.random::<f64>()).collect();
    let mut ws = ParetoWorkspace::default();
    ws.sort(&objectives, 4);
    let mut points: Vec<[f64; 2]> = (0..200)
        .map(|_| [rng.random::<f64>(), rng.random::<f64>()])
        .collect();
    let n = count(|| {
        for _ in 0..3 {
            ws.sort(&objectives, 4);
            std::hint::black_box(hypervolume_2d(&mut points, [1.1, 1.1]).unwrap());
        }
    });
    assert_eq!(n, 0, "sort + hypervolume: {n} allocations");

    // The manipulability objective's sample loop.
    let model = Model::from_description(&ModuleDesign::spec_default(4).robot(0.04, 9.81)).unwrap();
    let mut mws = ManipulabilityWorkspace::new(&model);
    let n = count(|| {
        std::hint::black_box(mean_manipulability(&model, &mut mws, &mut rng, 50).unwrap());
    });
    assert_eq!(n, 0, "mean_manipulability: {n} allocations");

    // Closed forms and utilities.
    let p = DesignParameters::default();
    let n = count(|| {
        let a = closed_form_alternatives(&p).unwrap();
        for x in &a {
            let u1 = workspace_utility(x.volume, Volume::from_cubic_centimetres(1500.0));
            let u2 = torque_utility(x.torque, Torque::from_newton_metres(4.0));
            std::hint::black_box(aggregate_utility(u1, u2, 0.65, 0.35));
        }
    });
    assert_eq!(n, 0, "closed forms + utilities: {n} allocations");
}
