//! Every control step and the reaching monitor allocate nothing once built (a counting global
//! allocator, in its own test binary).

use modex_control::{
    BelbicSmcLawAParams, BelbicSmcLawBParams, ComputedTorqueParams, ControlInput, ControllerParams,
    CueErrorWeight, LqrParams, MonitorParams, ReachingMonitor, ReachingSample, SmcParams,
};
use modex_kinematics::dissertation_7dof;
use modex_lie::testing::{CountingAllocator, count_allocations as count};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn control_steps_do_not_allocate() {
    assert!(count(|| drop(std::hint::black_box(vec![1u8; 16]))) > 0);
    let model = dissertation_7dof();
    let n = model.nq();
    let mut law_a = BelbicSmcLawAParams::e9();
    law_a.cue_error_weight = CueErrorWeight::StateIncrement;
    let laws = [
        ControllerParams::ComputedTorque(ComputedTorqueParams::critically_damped(n, 20.0).unwrap()),
        ControllerParams::Smc(SmcParams::e9()),
        ControllerParams::Smc(SmcParams::e9().with_boundary_layer(vec![0.1; 7])),
        ControllerParams::BelbicSmcLawA(BelbicSmcLawAParams::e9()),
        ControllerParams::BelbicSmcLawA(law_a),
        ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams::e9()),
        ControllerParams::Lqr(LqrParams::e9()),
        // The gain solved (linearisation, Riccati equation) at every sample.
        ControllerParams::Lqr(LqrParams {
            gain_period: 0.0,
            ..LqrParams::e9()
        }),
        // Per module: forward kinematics for the module bases, one law per module.
        ControllerParams::Decentralised(Box::new(ControllerParams::Smc(SmcParams::e9()))),
        ControllerParams::Decentralised(Box::new(ControllerParams::BelbicSmcLawB(
            BelbicSmcLawBParams::e9(),
        ))),
    ];
    let q: Vec<f64> = (0..n).map(|i| 0.01 * i as f64).collect();
    let qd: Vec<f64> = (0..n).map(|i| 0.1 - 0.02 * i as f64).collect();
    let q_d: Vec<f64> = (0..n).map(|i| 0.012 * i as f64).collect();
    let qd_d = vec![0.05; n];
    let qdd_d = vec![0.3; n];
    let gains = SmcParams::e9().switching_gain;
    for params in laws {
        let mut c = params.build(&model).unwrap();
        let mut monitor = ReachingMonitor::new(
            &model,
            MonitorParams {
                reaching_rate: vec![0.0; n],
                max_recorded: 4,
            },
        )
        .unwrap();
        let allocations = count(|| {
            for k in 0..20 {
                let shift = 1e-3 * k as f64;
                let qk: [f64; 7] = std::array::from_fn(|i| q[i] + shift);
                let out = c
                    .step(&ControlInput {
                        q: &qk,
                        qd: &qd,
                        q_desired: &q_d,
                        qd_desired: &qd_d,
                        qdd_desired: &qdd_d,
                        sample_time: 1e-5,
                    })
                    .unwrap();
                monitor
                    .observe(&ReachingSample {
                        q: &qk,
                        qd: &qd,
                        qdd: &qdd_d,
                        output: out,
                        switching_gain: &gains,
                        sample_time: 1e-5,
                    })
                    .unwrap();
            }
        });
        assert_eq!(allocations, 0, "{:?}: {allocations} allocations", c.law());
    }
}
