//! The sharding contract (DESIGN §9): 1 shard and 4 shards merge to the same table, duplicate
//! and missing tasks and foreign config hashes are errors, finished shards are skipped, shard
//! specs parse with clear errors, and one NSGA-II generation runs as a sharded design sweep.

use modex_design_opt::design_problem::{DesignProblemConfig, DesignSweep, DesignSweepConfig};
use modex_design_opt::nsga2::{self, Nsga2, Nsga2Options, Problem};
use modex_design_opt::{DesignError, DesignEvaluation, DesignProblem};
use modex_sweep::{
    ConfigHash, Shard, ShardFile, ShardOutcome, Sweep, SweepError, canonical_json, config_hash,
    fnv1a64, merge, merge_dir, read_shard_file, run_all, run_shard, shard_files, write_json_atomic,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A fresh, empty folder under the test target's temporary directory.
fn fresh_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("design-opt-sweep-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    dir
}

#[derive(Serialize)]
struct ToyConfig {
    seed: u64,
    tasks: u64,
    scale: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct ToyResult {
    task: u64,
    value: f64,
}

/// Task t: a draw from stream t of the seed, scaled.
struct Toy(ToyConfig);

impl Sweep for Toy {
    const KIND: &'static str = "toy";
    type Config = ToyConfig;
    type Output = ToyResult;
    type Error = DesignError;
    fn config(&self) -> &ToyConfig {
        &self.0
    }
    fn seed(&self) -> u64 {
        self.0.seed
    }
    fn task_count(&self) -> u64 {
        self.0.tasks
    }
    fn run_task(&self, task: u64) -> Result<ToyResult, DesignError> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.0.seed);
        rng.set_stream(task);
        Ok(ToyResult {
            task,
            value: self.0.scale * rng.random::<f64>(),
        })
    }
}

fn toy(tasks: u64) -> Toy {
    Toy(ToyConfig {
        seed: 5,
        tasks,
        scale: 2.0,
    })
}

fn run_shards<S: Sweep>(sweep: &S, n: u64, dir: &Path) {
    for i in 0..n {
        let shard = Shard::new(i, n).expect("i < n");
        let outcome = run_shard(sweep, shard, dir).expect("the shard runs");
        assert!(
            matches!(outcome, ShardOutcome::Written { .. }),
            "{outcome:?}"
        );
    }
}

#[test]
fn one_shard_and_four_shards_merge_to_the_same_table() {
    let sweep = toy(23);
    let (d1, d4) = (fresh_dir("one"), fresh_dir("four"));
    run_shards(&sweep, 1, &d1);
    run_shards(&sweep, 4, &d4);
    let hash = config_hash(sweep.config()).unwrap();
    let m1 = merge_dir::<ToyResult>(&d1, Some(hash)).unwrap();
    let m4 = merge_dir::<ToyResult>(&d4, Some(hash)).unwrap();
    assert_eq!(m1.results, m4.results);
    assert_eq!(m1.results, run_all(&sweep).unwrap());
    assert!(
        m1.results
            .iter()
            .enumerate()
            .all(|(t, r)| r.task == t as u64)
    );
    assert_eq!((m4.manifest.task_count, m4.manifest.shard_count), (23, 4));
    assert_eq!(m4.manifest.config_hash, hash);
    assert_eq!(m4.manifest.seed, 5);
    assert_eq!(m4.manifest.git_revision, None);
    let names: Vec<String> = m4
        .manifest
        .shard_files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "shard-0000-of-0004.json",
            "shard-0001-of-0004.json",
            "shard-0002-of-0004.json",
            "shard-0003-of-0004.json"
        ]
    );
    // Shard 3 of 4 holds tasks 3, 7, 11, 15, 19.
    let f: ShardFile<ToyResult> = read_shard_file(&d4.join("shard-0003-of-0004.json")).unwrap();
    let ids: Vec<u64> = f.results.iter().map(|r| r.task).collect();
    assert_eq!(ids, [3, 7, 11, 15, 19]);
    // Any result type reads: the generic merge a command line would use.
    let generic = merge_dir::<serde_json::Value>(&d4, None).unwrap();
    assert_eq!(generic.results.len(), 23);
    // More shards than tasks: the extra shards are empty files, the merge still succeeds.
    let d30 = fresh_dir("thirty");
    run_shards(&sweep, 30, &d30);
    assert_eq!(
        merge_dir::<ToyResult>(&d30, Some(hash)).unwrap().results,
        m1.results
    );
}

#[test]
fn a_rerun_skips_finished_shards_and_refuses_foreign_ones() {
    let sweep = toy(10);
    let dir = fresh_dir("rerun");
    let shard = Shard::new(1, 3).unwrap();
    let path = dir.join(shard.file_name());
    assert!(matches!(
        run_shard(&sweep, shard, &dir).unwrap(),
        ShardOutcome::Written { tasks: 3, .. }
    ));
    let before = std::fs::read(&path).unwrap();
    assert_eq!(
        run_shard(&sweep, shard, &dir).unwrap(),
        ShardOutcome::Skipped { path: path.clone() }
    );
    assert_eq!(std::fs::read(&path).unwrap(), before);
    // Another config in the same folder: an error, and the file is left alone.
    let other = Toy(ToyConfig {
        scale: 3.0,
        ..sweep.0
    });
    let err = run_shard(&other, shard, &dir).unwrap_err();
    assert!(
        matches!(err, SweepError::ConfigHashMismatch { .. }),
        "{err}"
    );
    assert!(err.to_string().contains("shard-0001-of-0003.json"), "{err}");
    assert_eq!(std::fs::read(&path).unwrap(), before);
    // No temporary files are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn missing_tasks_are_an_error_naming_ids_and_files() {
    let sweep = toy(10);
    let dir = fresh_dir("missing");
    for i in [0, 2] {
        run_shard(&sweep, Shard::new(i, 3).unwrap(), &dir).unwrap();
    }
    let err = merge_dir::<ToyResult>(&dir, None).unwrap_err();
    match &err {
        SweepError::MissingTasks {
            count,
            tasks,
            files,
        } => {
            assert_eq!(*count, 3);
            assert_eq!(tasks, &[1, 4, 7]);
            assert_eq!(files, &["shard-0001-of-0003.json (absent)"]);
        }
        other => panic!("{other}"),
    }
    println!("{err}");
    // A shard file with a result removed: "incomplete".
    run_shard(&sweep, Shard::new(1, 3).unwrap(), &dir).unwrap();
    let path = dir.join("shard-0001-of-0003.json");
    let mut f: ShardFile<ToyResult> = read_shard_file(&path).unwrap();
    f.results.remove(1);
    write_json_atomic(&path, &f).unwrap();
    let err = merge_dir::<ToyResult>(&dir, None).unwrap_err();
    assert!(
        err.to_string().contains("[4]") && err.to_string().contains("incomplete"),
        "{err}"
    );
    assert!(matches!(
        merge::<ToyResult>(&[], None),
        Err(SweepError::Empty { .. })
    ));
}

#[test]
fn duplicate_tasks_are_an_error_naming_ids_and_files() {
    let sweep = toy(8);
    let dir = fresh_dir("duplicate");
    run_shards(&sweep, 2, &dir);
    // The same shard twice (a copied file).
    let a = dir.join("shard-0001-of-0002.json");
    let copy = dir.join("shard-0001-of-0002-copy.json");
    std::fs::copy(&a, &copy).unwrap();
    let err = merge_dir::<ToyResult>(&dir, None).unwrap_err();
    match &err {
        SweepError::DuplicateTasks { tasks, files } => {
            assert_eq!(tasks, &[1, 3, 5, 7]);
            // Files in name order: "…-copy.json" sorts before ".json".
            assert_eq!(files, &[copy.clone(), a.clone()]);
        }
        other => panic!("{other}"),
    }
    println!("{err}");
    std::fs::remove_file(&copy).unwrap();
    // A task listed twice inside one file.
    let mut f: ShardFile<ToyResult> = read_shard_file(&a).unwrap();
    f.results.push(f.results[0].clone());
    write_json_atomic(&a, &f).unwrap();
    assert!(matches!(
        merge_dir::<ToyResult>(&dir, None),
        Err(SweepError::DuplicateTasks { .. })
    ));
    // A task in the wrong shard.
    f.results.pop();
    f.results[0].task = 2;
    write_json_atomic(&a, &f).unwrap();
    assert!(matches!(
        merge_dir::<ToyResult>(&dir, None),
        Err(SweepError::TaskNotInShard { task: 2, .. })
    ));
}

#[test]
fn a_mismatched_config_hash_is_an_error() {
    let sweep = toy(6);
    let other = Toy(ToyConfig {
        scale: 1.0,
        ..toy(6).0
    });
    let dir = fresh_dir("hash");
    run_shard(&sweep, Shard::new(0, 2).unwrap(), &dir).unwrap();
    run_shard(&other, Shard::new(1, 2).unwrap(), &dir).unwrap();
    let err = merge_dir::<ToyResult>(&dir, None).unwrap_err();
    assert!(
        matches!(err, SweepError::ConfigHashMismatch { .. }),
        "{err}"
    );
    println!("{err}");
    // Against an expected hash, even a consistent set of another config is refused.
    let d2 = fresh_dir("hash-expected");
    run_shards(&other, 2, &d2);
    let expected = config_hash(sweep.config()).unwrap();
    assert!(matches!(
        merge_dir::<ToyResult>(&d2, Some(expected)),
        Err(SweepError::ConfigHashMismatch { .. })
    ));
    // Files of different shard counts do not mix.
    let d3 = fresh_dir("counts");
    run_shard(&sweep, Shard::new(0, 2).unwrap(), &d3).unwrap();
    run_shard(&sweep, Shard::new(1, 3).unwrap(), &d3).unwrap();
    assert!(matches!(
        merge_dir::<ToyResult>(&d3, None),
        Err(SweepError::InconsistentShards {
            what: "shard count",
            ..
        })
    ));
}

#[test]
fn fnv1a64_and_the_canonical_config_hash() {
    // Published FNV-1a 64 test vectors.
    assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    // Canonical JSON sorts keys at every level, whatever the field order.
    #[derive(Serialize)]
    struct A {
        b: u32,
        a: Inner,
    }
    #[derive(Serialize)]
    struct Inner {
        z: f64,
        y: Vec<u8>,
    }
    let v = A {
        b: 1,
        a: Inner {
            z: 0.1,
            y: vec![1, 2],
        },
    };
    assert_eq!(
        canonical_json(&v).unwrap(),
        r#"{"a":{"y":[1,2],"z":0.1},"b":1}"#
    );
    let from_map = serde_json::json!({"b": 1, "a": {"z": 0.1, "y": [1, 2]}});
    assert_eq!(config_hash(&v).unwrap(), config_hash(&from_map).unwrap());
    assert_ne!(
        config_hash(&v).unwrap(),
        config_hash(&serde_json::json!({"b": 2, "a": {"z": 0.1, "y": [1, 2]}})).unwrap()
    );
    let h = config_hash(&v).unwrap();
    let text = serde_json::to_string(&h).unwrap();
    assert_eq!(text.len(), 18, "{text}");
    assert_eq!(serde_json::from_str::<ConfigHash>(&text).unwrap(), h);
    assert!(serde_json::from_str::<ConfigHash>("\"12\"").is_err());
}

#[test]
fn shard_specs_parse_with_clear_errors() {
    assert_eq!(
        "2/5".parse::<Shard>().unwrap(),
        Shard { index: 2, count: 5 }
    );
    assert_eq!(" 0 / 1 ".parse::<Shard>().unwrap(), Shard::ALL);
    for (text, needle) in [
        ("5/5", "must be < N = 5"),
        ("7/3", "must be < N = 3"),
        ("0/0", "must be >= 1"),
        ("a/4", "`a` is not a non-negative integer"),
        ("1/x", "`x` is not"),
        ("-1/4", "`-1` is not"),
        ("3", "expected I/N"),
    ] {
        let err = text.parse::<Shard>().unwrap_err();
        assert!(err.to_string().contains(needle), "{text}: {err}");
        assert!(err.to_string().contains(text.trim()), "{text}: {err}");
    }
    let s = Shard::new(1, 4).unwrap();
    assert!(s.selects(5) && !s.selects(6));
    assert_eq!(s.tasks(10).collect::<Vec<_>>(), [1, 5, 9]);
    assert_eq!(s.to_string(), "1/4");
}

#[test]
fn shards_from_scheduler_variables() {
    let vars = |pairs: &'static [(&'static str, &'static str)]| {
        move |name: &str| {
            pairs
                .iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| (*v).to_string())
        }
    };
    // Slurm: index relative to SLURM_ARRAY_TASK_MIN (an array 1-8).
    let slurm = vars(&[
        ("SLURM_ARRAY_TASK_ID", "3"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
        ("SLURM_ARRAY_TASK_COUNT", "8"),
    ]);
    assert_eq!(
        Shard::from_vars(slurm, None).unwrap(),
        Some(Shard { index: 2, count: 8 })
    );
    let slurm0 = vars(&[
        ("SLURM_ARRAY_TASK_ID", "7"),
        ("SLURM_ARRAY_TASK_COUNT", "8"),
    ]);
    assert_eq!(
        Shard::from_vars(slurm0, None).unwrap(),
        Some(Shard { index: 7, count: 8 })
    );
    let beyond = vars(&[
        ("SLURM_ARRAY_TASK_ID", "8"),
        ("SLURM_ARRAY_TASK_COUNT", "8"),
    ]);
    assert!(
        Shard::from_vars(beyond, None)
            .unwrap_err()
            .to_string()
            .contains("must be < N = 8")
    );
    let junk = vars(&[("SLURM_ARRAY_TASK_ID", "x1")]);
    assert!(
        Shard::from_vars(junk, Some(4))
            .unwrap_err()
            .to_string()
            .contains("SLURM_ARRAY_TASK_ID=x1")
    );
    // Kubernetes Indexed Jobs: the count (completions) must be given.
    let k8s = vars(&[("JOB_COMPLETION_INDEX", "4")]);
    assert_eq!(
        Shard::from_vars(k8s, Some(6)).unwrap(),
        Some(Shard { index: 4, count: 6 })
    );
    let err = Shard::from_vars(vars(&[("JOB_COMPLETION_INDEX", "4")]), None).unwrap_err();
    assert!(err.to_string().contains("completions"), "{err}");
    assert_eq!(Shard::from_vars(vars(&[]), Some(3)).unwrap(), None);
}

#[test]
fn an_nsga2_generation_runs_as_a_sharded_design_sweep() {
    let problem_config = DesignProblemConfig {
        workspace_samples: 10_000,
        manipulability_samples: 50,
        ..DesignProblemConfig::default()
    };
    let problem = DesignProblem::new(problem_config).unwrap();
    let options = Nsga2Options {
        population: 8,
        generations: 1,
        seed: 2,
        ..Nsga2Options::default()
    };
    let direct = nsga2::run(&problem, &options).unwrap();
    // The same run, each generation's evaluations sharded 3 ways through files.
    let mut state = Nsga2::new(
        problem.variables().to_vec(),
        problem.senses().to_vec(),
        options.clone(),
    )
    .unwrap();
    for g in 0..=options.generations {
        let config = DesignSweepConfig {
            problem: problem_config,
            candidates: state.ask().to_vec(),
        };
        // Through a file, as a job array would receive it.
        let dir = fresh_dir(&format!("nsga-{g}"));
        write_json_atomic(&dir.join("config.json"), &config).unwrap();
        let text = std::fs::read_to_string(dir.join("config.json")).unwrap();
        let sweep = DesignSweep::new(serde_json::from_str(&text).unwrap()).unwrap();
        assert_eq!(
            config_hash(sweep.config()).unwrap(),
            config_hash(&config).unwrap()
        );
        run_shards(&sweep, 3, &dir);
        assert_eq!(shard_files(&dir).unwrap().len(), 3);
        let merged =
            merge_dir::<DesignEvaluation>(&dir, Some(config_hash(&config).unwrap())).unwrap();
        let objectives = merged
            .results
            .iter()
            .map(|e| e.objectives().to_vec())
            .collect();
        state.tell(objectives).unwrap();
    }
    assert_eq!(state.report(), direct);
}
