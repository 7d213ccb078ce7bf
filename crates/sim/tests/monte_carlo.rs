//! The E8 Monte Carlo as a sweep: bit-identical on 1 and 2 threads and across shard splits.

use modex_sim::monte_carlo::{MonteCarloRun, SingleLinkMonteCarlo, SingleLinkMonteCarloConfig};
use modex_sweep::{Shard, Sweep, merge_dir, run_all, run_shard};

fn sweep() -> SingleLinkMonteCarlo {
    let mut config =
        SingleLinkMonteCarloConfig::e8(&["smc-sign", "belbic-smc-law-b"], 3, 11).expect("labels");
    config.duration = 0.05;
    SingleLinkMonteCarlo::new(config).expect("valid")
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a pool")
        .install(f)
}

#[test]
fn monte_carlo_depends_on_the_task_only() {
    let s = sweep();
    assert_eq!(s.task_count(), 6);
    let one = in_pool(1, || run_all(&s).expect("runs"));
    let two = in_pool(2, || run_all(&s).expect("runs"));
    assert_eq!(one, two);
    // Draws differ, controllers alternate.
    assert_eq!(one[0].controller, "smc-sign");
    assert_eq!(one[1].controller, "belbic-smc-law-b");
    assert_ne!(one[0].joints, one[2].joints);
    // Three shards through files merge to the same table.
    let dir = std::env::temp_dir().join(format!("modex-mc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for i in 0..3 {
        run_shard(&s, Shard::new(i, 3).expect("shard"), &dir).expect("shard runs");
    }
    let merged = merge_dir::<MonteCarloRun>(&dir, None).expect("merges");
    assert_eq!(merged.results, one);
    let _ = std::fs::remove_dir_all(&dir);
    // Invalid configs are errors.
    let mut bad = s.config().clone();
    bad.max_uncertainty = 1.5;
    assert!(SingleLinkMonteCarlo::new(bad).is_err());
    assert!(SingleLinkMonteCarloConfig::e8(&["pid"], 1, 0).is_err());
}

#[test]
fn a_task_count_beyond_u64_is_an_error_naming_draws() {
    let mut config =
        SingleLinkMonteCarloConfig::e8(&["smc-sign", "belbic-smc-law-b"], 1, 0).expect("labels");
    config.draws = u64::MAX;
    let err = SingleLinkMonteCarlo::new(config)
        .expect_err("2 × u64::MAX tasks")
        .to_string();
    assert!(err.contains("draws"), "{err}");
}

#[test]
fn an_unknown_label_or_bad_parameters_name_the_controller() {
    let e = SingleLinkMonteCarloConfig::e8(&["smc-sign", "pid"], 3, 11).unwrap_err();
    assert!(
        matches!(&e, modex_sim::SimError::UnknownController { label, known }
            if label == "pid" && known.len() == 5 && known.iter().any(|k| k == "lqr")),
        "{e:?}"
    );
    assert!(
        e.to_string().contains("`pid`") && e.to_string().contains("smc-sign"),
        "{e}"
    );
    let mut config = SingleLinkMonteCarloConfig::e8(&["smc-sign"], 3, 11).expect("labels");
    if let modex_control::ControllerParams::Smc(p) = &mut config.controllers[0].1 {
        p.switching_gain[1] = -1.0;
    }
    let Err(e) = SingleLinkMonteCarlo::new(config) else {
        panic!("a negative gain is refused");
    };
    assert!(
        matches!(&e, modex_sim::SimError::InvalidController { label, .. } if label == "smc-sign"),
        "{e:?}"
    );
    assert!(e.to_string().contains("switching_gain"), "{e}");
}
