//! RNEA, CRBA, ABA, h, φ, C, the energies, M⁻¹ and the derivatives allocate nothing once
//! `Data` exists (a counting global allocator, in its own test binary).

use modex_dynamics::{
    Data, aba, aba_derivatives, coriolis_matrix, crba, generalized_gravity, gravity_derivative,
    kinetic_energy, mass_matrix_cholesky, minverse, nonlinear_effects, potential_energy, rnea,
    rnea_derivatives, solve_mass_matrix,
};
use modex_kinematics::Model;
use modex_kinematics::module::defaults;
use modex_lie::testing::{CountingAllocator, count_allocations as count};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn dynamics_hot_paths_do_not_allocate() {
    assert!(count(|| drop(std::hint::black_box(vec![1u8; 16]))) > 0);
    for desc in [defaults::dissertation_7dof(), defaults::hyper_chain(33)] {
        let model = Model::from_description(&desc).unwrap();
        let mut data = Data::new(&model);
        let n = model.nq();
        let q: Vec<f64> = (0..n).map(|i| 0.01 * i as f64).collect();
        let v: Vec<f64> = (0..n).map(|i| 0.1 - 0.02 * i as f64).collect();
        let mut b = v.clone();
        let allocations = count(|| {
            for _ in 0..5 {
                rnea(&model, &mut data, &q, &v, &v).unwrap();
                crba(&model, &mut data, &q).unwrap();
                mass_matrix_cholesky(&model, &mut data).unwrap();
                solve_mass_matrix(&model, &data, &mut b).unwrap();
                aba(&model, &mut data, &q, &v, &v).unwrap();
                nonlinear_effects(&model, &mut data, &q, &v).unwrap();
                generalized_gravity(&model, &mut data, &q).unwrap();
                coriolis_matrix(&model, &mut data, &q, &v).unwrap();
                std::hint::black_box(kinetic_energy(&model, &mut data, &q, &v).unwrap());
                std::hint::black_box(potential_energy(&model, &mut data, &q).unwrap());
                rnea_derivatives(&model, &mut data, &q, &v, &v).unwrap();
                gravity_derivative(&model, &mut data, &q).unwrap();
                aba_derivatives(&model, &mut data, &q, &v, &v).unwrap();
                minverse(&model, &mut data, &q).unwrap();
            }
        });
        assert_eq!(allocations, 0, "{}: {allocations} allocations", model.name);
    }
}
